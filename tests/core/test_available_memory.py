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
    """The room under ``ulimit -v`` is the limit less the address space the process has
    mapped already (the interpreter, numpy, VTK later): a picture that needs 2 GiB does
    not fit under a 3 GiB limit in a process of 1.6 GiB."""
    limit = 3 * 2**30
    code = (
        "import resource\n"
        "hard = resource.getrlimit(resource.RLIMIT_AS)[1]\n"
        f"resource.setrlimit(resource.RLIMIT_AS, ({limit}, hard))\n"
        "from kviewer.core.budget import available_memory\n"
        "print(available_memory())\n"
        "print([ln for ln in open('/proc/self/status') if ln.startswith('VmSize')][0])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    have, _, kb, _ = out.stdout.split()  # "N", "VmSize:", "K", "kB"
    have, mapped = int(have), int(kb) * 1024
    assert 0 < mapped < limit
    assert have <= limit - mapped + 2**25  # (the process grows a little meanwhile)
    if meminfo_available() > 2 * limit:
        assert have >= limit - mapped - 2**25
    assert resource.getrlimit(resource.RLIMIT_AS)[0] != limit  # this process untouched
