#!/usr/bin/python3
"""The Dockerfile's runtime stage installs the package of every shared library the built programs
load (ldd), directly or as a dependency, or it is in debian:bookworm-slim already (priority
required, and their dependencies). Worked out offline from this machine's dpkg database, which
holds the same Debian 12 packages. Then the same with one listed package dropped, which must fail,
so the check is shown able to fail.

Usage: runtime_libs_test.py --dockerfile deploy/Dockerfile BINARY...
"""
import argparse
import os
import re
import subprocess
import sys


def runtime_packages(dockerfile):
    """The packages of the last stage's `apt-get install` lines."""
    with open(dockerfile, encoding="utf-8") as f:
        text = f.read()
    runtime = text[text.rfind("\nFROM "):].replace("\\\n", " ")
    packages = []
    for line in re.findall(r"apt-get install ([^&\n]*)", runtime):
        packages += [w for w in line.split() if not w.startswith("-")]
    return packages


def dpkg_database():
    """package (without :arch) -> (dependencies, priority) of the installed packages."""
    out = subprocess.run(["dpkg-query", "-W", "-f",
                          "${Package}\t${Status}\t${Priority}\t${Pre-Depends}\t${Depends}\n"],
                         capture_output=True, text=True, check=True).stdout
    db = {}
    for line in out.splitlines():
        name, status, priority, pre, deps = (line.split("\t") + [""] * 5)[:5]
        if not status.endswith(" installed"):
            continue
        names = []
        for clause in (pre + "," + deps).split(","):
            # Every installed alternative of "a | b" counts (which one the image gets is apt's pick).
            names += [re.split(r"[\s(:]", alt.strip())[0] for alt in clause.split("|") if alt.strip()]
        db[name] = ([n for n in names if n], priority)
    return db


def closure(roots, db):
    seen, todo = set(), list(roots)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        todo += [d for d in db.get(name, ([], ""))[0] if d in db]
    return seen


def owners(paths):
    """library path -> the package holding it (None: no package), with one dpkg -S call. usrmerge:
    dpkg may know a file under /lib or /usr/lib, so both spellings are asked."""
    candidates = {}
    for path in paths:
        real = os.path.realpath(path)
        for p in {path, real}:
            for c in (p, p[4:] if p.startswith("/usr/") else "/usr" + p):
                candidates.setdefault(c, set()).add(path)
    proc = subprocess.run(["dpkg", "-S", *sorted(candidates)], capture_output=True, text=True,
                          check=False)
    found = {path: None for path in paths}
    for line in proc.stdout.splitlines():
        pkgs, _, file = line.partition(": ")
        for path in candidates.get(file.strip(), ()):
            found[path] = pkgs.split(",")[0].split(":")[0].strip()
    return found


def libraries(binary):
    out = subprocess.run(["ldd", binary], capture_output=True, text=True, check=True).stdout
    return sorted(set(re.findall(r"=>\s+(/\S+)", out)))


def missing(packages, needed, db):
    have = closure(packages, db) | closure([p for p, (_, prio) in db.items() if prio == "required"], db)
    return sorted({pkg for pkg in needed.values() if pkg not in have})


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--dockerfile", required=True)
    parser.add_argument("binaries", nargs="+")
    args = parser.parse_args()
    packages = runtime_packages(args.dockerfile)
    db = dpkg_database()
    failures = []
    if not packages:
        failures.append("no apt-get install packages found in the runtime stage")
    for p in packages:
        if p not in db:
            failures.append(f"{p} (runtime stage) is not a Debian package installed here: "
                            "misspelt, or not the one the -dev packages bring")
    needed = {}
    libs = sorted({lib for binary in args.binaries for lib in libraries(binary)})
    for lib, pkg in owners(libs).items():
        if pkg is None:
            failures.append(f"{lib} (loaded by {' '.join(args.binaries)}) belongs to no Debian package")
        else:
            needed[lib] = pkg
    print(f"runtime stage: {' '.join(packages)}")
    print("libraries: " + ", ".join(f"{os.path.basename(l)} ({p})" for l, p in needed.items()))
    lacking = missing(packages, needed, db)
    if lacking:
        failures.append(f"the runtime stage lacks {lacking} (libraries the programs load)")
    # Able to fail: without the packages of a library the programs do load, the check must say so.
    direct = [p for p in packages if p in needed.values()]
    if not direct:
        failures.append("no runtime package is one of the programs' libraries' (nothing to drop)")
    else:
        dropped = direct[0]
        if dropped not in missing([p for p in packages if p != dropped], needed, db):
            failures.append(f"with {dropped} dropped the check still passes")
        else:
            print(f"ok: with {dropped} dropped the check fails")
    for failure in failures:
        print("FAIL " + failure)
    print("PASSED" if not failures else "FAILED")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
