#!/usr/bin/python3
"""Runs a command under the in-process parts of parapick.service, built as systemd 252 builds them:

  SystemCallFilter=@system-service, then ~@privileged @resources, SystemCallErrorNumber=EPERM
      one seccomp filter: the allow list (the groups expanded from `systemd-analyze syscall-filter`,
      the deny groups taken out of it), anything else fails with EPERM;
  MemoryDenyWriteExecute=yes
      a second filter: mmap of writable and executable memory, and mprotect/pkey_mprotect to
      executable, fail with EPERM; shmat with SHM_EXEC too;
  RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6
      a third filter: socket() of any other family fails with EAFNOSUPPORT.

Stacked filters take the strictest answer, as the service's do. The caller has already set
no_new_privs and dropped to the service user (setpriv), as systemd does before it loads them.

Usage: confine.py COMMAND [ARGS...]   (exec's COMMAND; exit 1 with a message if a filter cannot load)
"""
import errno
import os
import socket
import subprocess
import sys

try:
    import seccomp  # Debian: python3-seccomp (scripts/install-deps.sh --test)
except ImportError:
    sys.exit("confine.py: python3-seccomp is missing (scripts/install-deps.sh --test installs it)")

PROT_WRITE, PROT_EXEC, SHM_EXEC = 0x2, 0x4, 0o100000


def syscall_groups():
    out = subprocess.run(["systemd-analyze", "syscall-filter"], capture_output=True, text=True, check=True).stdout
    groups, current = {}, None
    for line in out.splitlines():
        if line.startswith("@"):
            current = line.split()[0]
            groups[current] = []
        elif current and line.strip() and not line.strip().startswith("#"):
            groups[current].append(line.strip())
    return groups


def expand(groups, name, seen=None):
    seen = set() if seen is None else seen
    calls = set()
    for entry in groups[name]:
        if entry.startswith("@"):
            if entry not in seen:
                seen.add(entry)
                calls |= expand(groups, entry, seen)
        else:
            calls.add(entry)
    return calls


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    groups = syscall_groups()
    allowed = expand(groups, "@system-service") - expand(groups, "@privileged") - expand(groups, "@resources")

    calls = seccomp.SyscallFilter(defaction=seccomp.ERRNO(errno.EPERM))
    for name in sorted(allowed):
        try:
            calls.add_rule(seccomp.ALLOW, name)
        except (RuntimeError, ValueError, OSError):
            pass  # a call this architecture does not have (systemd skips those too)

    wx = seccomp.SyscallFilter(defaction=seccomp.ALLOW)
    both = PROT_WRITE | PROT_EXEC
    wx.add_rule(seccomp.ERRNO(errno.EPERM), "mmap", seccomp.Arg(2, seccomp.MASKED_EQ, both, both))
    wx.add_rule(seccomp.ERRNO(errno.EPERM), "mprotect", seccomp.Arg(2, seccomp.MASKED_EQ, PROT_EXEC, PROT_EXEC))
    wx.add_rule(seccomp.ERRNO(errno.EPERM), "pkey_mprotect", seccomp.Arg(2, seccomp.MASKED_EQ, PROT_EXEC, PROT_EXEC))
    wx.add_rule(seccomp.ERRNO(errno.EPERM), "shmat", seccomp.Arg(2, seccomp.MASKED_EQ, SHM_EXEC, SHM_EXEC))

    families = seccomp.SyscallFilter(defaction=seccomp.ALLOW)
    for family in range(1, 46):
        if family not in (socket.AF_UNIX, socket.AF_INET, socket.AF_INET6):
            families.add_rule(seccomp.ERRNO(errno.EAFNOSUPPORT), "socket", seccomp.Arg(0, seccomp.EQ, family))

    for f in (families, wx, calls):  # the allow list last: after it, loading another is not allowed
        f.load()
    os.execv(sys.argv[1], sys.argv[1:])


if __name__ == "__main__":
    main()
