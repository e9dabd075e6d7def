"""Helpers shared by the pytest suites of the two programs (imported by tests/test_*.py)."""
import functools
import pathlib
import re
import subprocess


def run(program, *args, cwd=None, timeout=120):
    """Runs a program with pipes (not a terminal) and returns (status, stdout, stderr) as text."""
    process = subprocess.run([program, *map(str, args)], cwd=cwd, capture_output=True, timeout=timeout)
    return (process.returncode, process.stdout.decode("utf-8", "replace"), process.stderr.decode("utf-8", "replace"))


def header(path):
    """The '# key: value' lines at the top of a corpus file, as {key: [values]}."""
    meta = {}
    with open(path, "rb") as f:
        for raw in f:
            line = raw.decode("utf-8", "replace").rstrip("\r\n")
            match = re.match(r"#\s*([a-z-]+):\s*(.*)$", line)
            if not match:
                break
            meta.setdefault(match.group(1), []).append(match.group(2).strip())
    return meta


@functools.lru_cache(maxsize=None)
def sanitized(program):
    """Whether the program is built with AddressSanitizer, which reserves terabytes of address space
    (an address-space limit makes it abort) and runs several times slower."""
    return b"__asan_init" in pathlib.Path(program).read_bytes()
