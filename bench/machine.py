"""What the bench scripts write about the machine they ran on."""
import platform


def cpu_name():
    """The CPU's model name (/proc/cpuinfo), or what platform says."""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"
