"""available_memory: what the machine really has for this process (the window refuses a
net beyond it instead of asking)."""

import resource
import subprocess
import sys

from kviewer.core.budget import available_memory


def meminfo_available() -> int:
    with open("/proc/meminfo") as fh:
        for line in fh:
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    raise AssertionError("no MemAvailable")


def test_available_memory_is_at_most_what_the_kernel_says_is_available():
    have = available_memory()
    assert 0 < have <= meminfo_available() * 1.05  # the kernel's figure moves meanwhile


def test_a_soft_address_space_limit_caps_the_available_memory():
    limit = 3 * 2**30
    code = (
        "import resource\n"
        "hard = resource.getrlimit(resource.RLIMIT_AS)[1]\n"
        f"resource.setrlimit(resource.RLIMIT_AS, ({limit}, hard))\n"
        "from kviewer.core.budget import available_memory\n"
        "print(available_memory())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    have = int(out.stdout)
    assert have == limit if meminfo_available() > 2 * limit else have <= limit
    assert resource.getrlimit(resource.RLIMIT_AS)[0] != limit  # this process untouched
