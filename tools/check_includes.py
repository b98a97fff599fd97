#!/usr/bin/env python3
"""The include rule: a module includes only its own headers and those of the modules below it.

Every `#include "mobimo/<module>/..."` or `#include <mobimo/<module>/...>` line in the tracked
C++ sources is checked against the layering below (written as data: who may include whom, the
lower modules' own dependencies included transitively). Files under include/mobimo/<module>/ and
src/<module>/ belong to <module>; apps/, tests/, bench/, docs/examples/ and peers/ may include
every module. Prints one line per violation (file:line: cause) and exits 1 when there is one.

Usage: tools/check_includes.py [REPOSITORY_ROOT]   (CTest: repo_include_rule)
       tools/check_includes.py --self-test         (CTest: repo_include_rule_self_test)
"""
import pathlib
import re
import subprocess
import sys
import tempfile

# module -> the modules it may include directly (its own headers always). The closure over this
# table is what a module may include; docs/architecture.md draws it.
LAYERS = {
    "core": [],
    "collision": ["core"],
    "scene": ["collision"],
    "plan": ["scene"],
    "reach": ["scene"],
    "world": ["core", "collision", "scene"],
    "imitation": ["core"],
    # motor reads and writes MVNX with the imitation module's reader and segment tables
    # (src/motor/recording_io.cpp, mvnx_writer.cpp)
    "motor": ["core", "imitation"],
    "control": ["core", "world"],
    "nav": ["world", "plan", "reach", "control"],
    "manip": ["world", "core", "collision", "plan", "control"],
    "assist": ["plan", "control", "world", "nav", "manip"],
    "bci": ["core", "assist"],
}
# folders whose files may include every module
UNRESTRICTED = ("apps/", "tests/", "bench/", "docs/examples/", "peers/", "python/")
SOURCE_SUFFIXES = (".hpp", ".h", ".cpp", ".cc", ".cxx", ".ipp", ".inl")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]mobimo/([A-Za-z0-9_]+)/([^>"]+)[>"]')


def allowed(module):
    """The modules `module` may include: itself and the closure of LAYERS."""
    seen, stack = {module}, list(LAYERS[module])
    while stack:
        m = stack.pop()
        if m not in seen:
            seen.add(m)
            stack.extend(LAYERS[m])
    return seen


def owner(path):
    """The module a repository-relative path belongs to, None for unrestricted or other files."""
    parts = path.split("/")
    if path.startswith(UNRESTRICTED):
        return None
    if len(parts) >= 3 and parts[0] == "include" and parts[1] == "mobimo":
        return parts[2]
    if len(parts) >= 2 and parts[0] == "src":
        return parts[1]
    return None


def tracked_sources(root):
    try:
        listed = subprocess.run(["git", "-C", str(root), "ls-files", "-co", "--exclude-standard"],
                                check=True, capture_output=True, text=True).stdout.split("\n")
    except (OSError, subprocess.CalledProcessError):
        listed = [str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()]
        listed = [p for p in listed if not p.startswith(("build", ".git"))]
    return sorted(p for p in listed if p.endswith(SOURCE_SUFFIXES) and (root / p).is_file())


def check(root):
    """Violations as 'file:line: cause' strings."""
    for module, below in LAYERS.items():
        for m in below:
            if m not in LAYERS:
                return [f"tools/check_includes.py: LAYERS: {module} names unknown module {m}"]
    closure = {m: allowed(m) for m in LAYERS}
    for module in LAYERS:  # the layering must be acyclic
        for m in closure[module] - {module}:
            if module in closure[m]:
                return [f"tools/check_includes.py: LAYERS: {module} and {m} include each other"]
    problems = []
    for path in tracked_sources(root):
        module = owner(path)
        if module is not None and module not in LAYERS:
            problems.append(f"{path}:1: module '{module}' is not in the include rule "
                            "(add it to LAYERS in tools/check_includes.py)")
            continue
        text = (root / path).read_text(encoding="utf-8", errors="replace")
        for number, line in enumerate(text.split("\n"), start=1):
            match = INCLUDE.match(line)
            if not match:
                continue
            included = match.group(1)
            if included not in LAYERS:
                problems.append(f"{path}:{number}: includes unknown module '{included}'")
            elif module is not None and included not in closure[module]:
                below = ", ".join(sorted(closure[module] - {module})) or "nothing"
                problems.append(f"{path}:{number}: {module} includes mobimo/{included}/"
                                f"{match.group(2)}, above it in the layering ({module} may "
                                f"include {below})")
    return problems


def self_test():
    """The check finds planted violations in a scratch tree and passes a clean one."""
    with tempfile.TemporaryDirectory() as scratch:
        root = pathlib.Path(scratch)
        files = {
            "src/core/clean.cpp": '#include <mobimo/core/model.hpp>\n',
            "src/nav/clean.cpp": '#include "mobimo/scene/scene.hpp"\n',  # through plan
            "apps/mobimo/main.cpp": '#include <mobimo/bci/x.hpp>\n',
            "src/core/up.cpp": '// comment\n#include <mobimo/plan/planner.hpp>\n',
            "include/mobimo/imitation/up.hpp": '#include "mobimo/motor/x.hpp"\n',
            "src/plan/unknown.cpp": '#include <mobimo/nowhere/x.hpp>\n',
        }
        for name, text in files.items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_text(text)
        found = sorted(p.split(": ")[0] for p in check(root))
        expected = ["include/mobimo/imitation/up.hpp:1", "src/core/up.cpp:2",
                    "src/plan/unknown.cpp:1"]
        if found != expected:
            print(f"self-test: expected violations {expected}, got {found}", file=sys.stderr)
            return 1
    print("check_includes: self-test passed (3 planted violations found, clean files pass)")
    return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else
                        pathlib.Path(__file__).resolve().parent.parent).resolve()
    problems = check(root)
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"check_includes: {len(problems)} violation(s) of the include rule", file=sys.stderr)
        return 1
    print(f"check_includes: {len(tracked_sources(root))} files follow the include rule")
    return 0


if __name__ == "__main__":
    sys.exit(main())
