/* machine.c - what machine a report was made on, and the directory it goes in. */
#define _POSIX_C_SOURCE 200809L
#include "plat.h"
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/utsname.h>

/* The value of the first cpuinfo line whose key starts with one of keys. */
static int cpu_model(char *buf, size_t cap)
{
	static const char *const keys[] = { "model name", "Hardware", "Processor", "cpu model", "CPU part" };
	char line[512];
	for (size_t k = 0; k < sizeof keys / sizeof *keys; k++) {
		FILE *f = fopen("/proc/cpuinfo", "r");
		if (!f)
			return -1;
		while (fgets(line, sizeof line, f)) {
			char *colon = strchr(line, ':');
			if (!colon || strncmp(line, keys[k], strlen(keys[k])))
				continue;
			char *v = colon + 1;
			while (*v == ' ' || *v == '\t')
				v++;
			v[strcspn(v, "\r\n")] = '\0';
			if (*v) {
				snprintf(buf, cap, "%s", v);
				fclose(f);
				return 0;
			}
		}
		fclose(f);
	}
	return -1;
}

void plat_machine(char *buf, size_t cap)
{
	struct utsname u;
	char cpu[256];
	if (cpu_model(cpu, sizeof cpu))
		snprintf(cpu, sizeof cpu, "unknown CPU");
	if (uname(&u) == 0)
		snprintf(buf, cap, "%s %s %s; %s", u.sysname, u.release, u.machine, cpu);
	else
		snprintf(buf, cap, "unknown system; %s", cpu);
}

int plat_mkdir(const char *path, struct rt_err *e)
{
	struct stat st;
	if (mkdir(path, 0777) == 0)
		return 0;
	if (errno == EEXIST && stat(path, &st) == 0 && S_ISDIR(st.st_mode))
		return 0;
	return rt_fail_rt(e, "%s: cannot create directory: %s", path, strerror(errno));
}
