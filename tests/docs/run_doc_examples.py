#!/usr/bin/env python3
"""Runs every command and example in README.md and docs/*.md as written.

usage: run_doc_examples.py SOURCE_DIR BUILD_DIR [--only PATTERN] [--list]

What counts as an example, by the fence's info string:
  ```sh    every line is a shell command (a trailing backslash continues it), run with bash
           from the root of a scratch copy of the source tree (below) whose `build` is
           BUILD_DIR. It must exit 0, or with the code its comment states ("exits 1").
  ```yaml  a block with top-level `start` and `goal` is a scenario: written to data/ (so a
           relative map path resolves as the docs say) and replayed; it must reach its goal
           (exit 0), or exit with the code a comment in it states. A block whose only top-level key is `variants` is a campaign's variant
           list: it replaces point_small.yaml's and the campaign runs one episode. Other
           yaml blocks are parts of a file shown key by key and are not run.
  ```python  run with /usr/bin/python3, PYTHONPATH naming the build tree's module (build/python),
           as README.md's Python section says.
  ```cpp   compiled by tests/CMakeLists.txt (docs_fragments; the architecture program also runs),
           not here.

Three adjustments, all stated here so that no one mistakes them for the commands:
  - `riskplan campaign` runs (not --export) get `--episodes 1` (an existing --episodes is
    replaced): the documented campaigns take minutes to hours; the rest of each command is
    as written.
  - Commands that configure or build `build` are not run (this test runs inside that build;
    run_tests.sh configures it and builds every target): their -D options must be cache
    entries of the build and their --target names targets of it.
  - Commands that CI itself runs as written (.ci/run: the README's two newcomer commands and
    the fuzz build) are not run again here; the test checks that .ci/run really contains them.

The scratch tree: every top-level entry of SOURCE_DIR is symlinked, except that data/ and docs/
are real directories of symlinks (examples write scenario files and figures there without
touching the source) and out/, results/ and the build directories are absent. Exit 0 when every
example passed; each failure is reported with its file, line and output.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

CAMPAIGN_EPISODES = 1
COMMAND_TIMEOUT_S = 900
EXPECTED_EXIT = re.compile(r"#.*\bexits? (\d+)")
CAMPAIGN_RUN = re.compile(r"\briskplan campaign\b(?![^|;&]*--export)(?! merge)")


def doc_files(source):
    files = [os.path.join(source, "README.md")]
    docs = os.path.join(source, "docs")
    files += sorted(os.path.join(docs, f) for f in os.listdir(docs) if f.endswith(".md"))
    return files


def fenced_blocks(path):
    """(info string, first line number of the body, body lines) of every fenced block."""
    blocks, info, start, body = [], None, 0, []
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            stripped = line.rstrip("\n")
            if info is None and stripped.startswith("```"):
                info, start, body = stripped[3:].strip(), number + 1, []
            elif info is not None and stripped.startswith("```"):
                blocks.append((info, start, body))
                info = None
            elif info is not None:
                body.append(stripped)
    return blocks


def shell_commands(start, body):
    """(line number, command) of a sh block; continuation lines are joined, comments kept."""
    commands, pending, pending_line = [], "", 0
    for offset, line in enumerate(body):
        if not pending:
            pending_line = start + offset
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        pending += line
        if pending.strip() and not pending.lstrip().startswith("#"):
            commands.append((pending_line, pending.strip()))
        pending = ""
    return commands


def normalised(text):
    return " ".join(text.replace("\\\n", " ").split())


def ci_commands(source):
    with open(os.path.join(source, ".ci", "run"), encoding="utf-8") as f:
        return normalised(f.read())


def run_by_ci(command):
    """The text .ci/run must contain when CI runs this command itself, else None.

    The README's two newcomer commands and the fuzz build run in CI as written; the documented
    fuzz run differs only in its length (an hour per target by hand, 15000 inputs in CI)."""
    bare = normalised(command.split("  #")[0])
    if bare in ("bash scripts/run_default.sh", "bash scripts/run_tests.sh"):
        return bare
    if "build-fuzz" in bare:
        return bare if bare.startswith("cmake") else "bash scripts/run_fuzz.sh build-fuzz"
    return None


def build_command_check(command):
    """A check for a documented command that configures or builds `build`, else None.

    The test runs inside that build directory, so it does not configure or build it again
    (run_tests.sh, which CI runs, configures it and builds every target). Instead it checks
    what the command names: every -D option is a cache entry of the build, every --target
    is one of its targets."""
    bare = normalised(command.split("  #")[0])
    words = bare.split()
    if not words or words[0] != "cmake" or "build" not in words:
        return None
    if "build-fuzz" in bare:
        return None
    checks = []
    for word in words:
        if word.startswith("-D") and "=" in word:
            name = word[2:].split("=")[0].split(":")[0]
            checks.append("grep -q '^%s[:=]' build/CMakeCache.txt || "
                          "{ echo 'not a cache entry of the build: %s'; false; }" % (name, name))
    if "--target" in words:
        targets = words[words.index("--target") + 1:]
        targets = [t for t in targets if not t.startswith("-")]
        checks.append("cmake --build build --target help > .targets")
        for target in targets:
            checks.append("grep -q '\\.\\.\\. %s$' .targets || "
                          "{ echo 'not a target of the build: %s'; false; }" % (target, target))
    return " && ".join("{ %s; }" % c for c in checks) if checks else "true"


def capped_campaign(command):
    if not CAMPAIGN_RUN.search(command):
        return command
    parts = re.split(r"(\s+#.*$)", command, maxsplit=1)
    head = parts[0]
    comment = "".join(parts[1:])

    def cap(match):
        segment = match.group(0)
        if re.search(r"--episodes\s+\S+", segment):
            return re.sub(r"--episodes\s+\S+", "--episodes %d" % CAMPAIGN_EPISODES, segment)
        return segment.rstrip() + " --episodes %d" % CAMPAIGN_EPISODES
    # Every `riskplan campaign …` up to the next shell separator gets the cap.
    head = re.sub(r"riskplan campaign [^|;&]*", cap, head)
    return head + comment


def mirror(source_dir, scratch_dir):
    """Real directories holding symlinks to the files, so that files written there stay in the
    scratch tree. docs/results/ is left out: figures a documented command writes land fresh."""
    os.mkdir(scratch_dir)
    for child in os.listdir(source_dir):
        target = os.path.join(source_dir, child)
        if os.path.isdir(target):
            if child != "results":
                mirror(target, os.path.join(scratch_dir, child))
            continue
        os.symlink(target, os.path.join(scratch_dir, child))


def scratch_tree(source, build):
    root = tempfile.mkdtemp(prefix="riskplan-docs-")
    skip = {"out", "results", ".git"}
    for entry in os.listdir(source):
        if entry in skip or entry.startswith("build"):
            continue
        target = os.path.join(source, entry)
        if entry in ("data", "docs") and os.path.isdir(target):
            mirror(target, os.path.join(root, entry))
            continue
        os.symlink(target, os.path.join(root, entry))
    os.symlink(os.path.abspath(build), os.path.join(root, "build"))
    return root


def run(command, cwd, env):
    began = time.monotonic()
    try:
        done = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=cwd, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              timeout=COMMAND_TIMEOUT_S)
        return done.returncode, done.stdout.decode(errors="replace"), time.monotonic() - began
    except subprocess.TimeoutExpired as e:
        return -1, (e.stdout or b"").decode(errors="replace") + "\n(timed out)", COMMAND_TIMEOUT_S


def top_level_keys(body):
    return [m.group(1) for line in body if (m := re.match(r"^([A-Za-z_]\w*):", line))]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("source")
    parser.add_argument("build")
    parser.add_argument("--only", default="", help="run only examples whose text contains this")
    parser.add_argument("--list", action="store_true", help="print the examples, run nothing")
    args = parser.parse_args()
    source, build = os.path.abspath(args.source), os.path.abspath(args.build)
    ci_text = ci_commands(source)

    examples = []  # (label, command, expected exit)
    yaml_index = 0
    for path in doc_files(source):
        rel = os.path.relpath(path, source)
        python_session = ""
        for info, start, body in fenced_blocks(path):
            if info == "sh":
                for line, command in shell_commands(start, body):
                    build_check = build_command_check(command)
                    if build_check is not None:
                        examples.append(("%s:%d (build command, checked)" % (rel, line),
                                         build_check, 0))
                        continue
                    in_ci = run_by_ci(command)
                    if in_ci is not None:
                        if in_ci not in ci_text:
                            examples.append(("%s:%d" % (rel, line),
                                             "echo '.ci/run does not run: %s'; false" % in_ci, 0))
                        continue
                    expected = EXPECTED_EXIT.search(command)
                    examples.append(("%s:%d" % (rel, line), capped_campaign(command),
                                     int(expected.group(1)) if expected else 0))
            elif info == "yaml":
                keys = top_level_keys(body)
                yaml_index += 1
                text = "\n".join(body) + "\n"
                if "start" in keys and "goal" in keys:
                    name = "data/doc_example_%d.yaml" % yaml_index
                    command = ("cat > %s <<'RISKPLAN_EOF'\n%sRISKPLAN_EOF\n"
                               "build/apps/riskplan replay %s --out out/doc_example_%d --no-plots"
                               % (name, text, name, yaml_index))
                    expected = EXPECTED_EXIT.search(text)
                    examples.append(("%s:%d (scenario)" % (rel, start), command,
                                     int(expected.group(1)) if expected else 0))
                elif keys == ["variants"]:
                    name = "doc_variants_%d.yaml" % yaml_index
                    command = (
                        "/usr/bin/python3 - <<'RISKPLAN_EOF'\n"
                        "import re\n"
                        "base = open('data/campaigns/point_small.yaml').read()\n"
                        "head = re.split(r'^variants:', base, flags=re.M)[0]\n"
                        "open('data/campaigns/%s', 'w').write(head + %r)\n"
                        "RISKPLAN_EOF\n"
                        "build/apps/riskplan campaign data/campaigns/%s --out out/%s --episodes 1 "
                        "--no-plots --quiet" % (name, text, name, name))
                    examples.append(("%s:%d (campaign variants)" % (rel, start), command, 0))
            elif info == "python":
                # A file's python blocks read as one session: each runs after the ones before
                # it (the later ones use the earlier imports and objects).
                python_session += "\n".join(body) + "\n"
                command = "/usr/bin/python3 - <<'RISKPLAN_EOF'\n%sRISKPLAN_EOF" % python_session
                examples.append(("%s:%d (python)" % (rel, start), command, 0))

    examples = [e for e in examples if args.only in e[1] or args.only in e[0]]
    if args.list:
        for label, command, expected in examples:
            print("%s  [exit %d]\n    %s" % (label, expected, command.replace("\n", "\n    ")))
        return 0
    if not examples:
        print("no examples found")
        return 1

    root = scratch_tree(source, build)
    python_path = os.path.join(root, "build", "python")
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join(p for p in (python_path, os.environ.get("PYTHONPATH"))
                                          if p))
    failures = 0
    try:
        for index, (label, command, expected) in enumerate(examples, 1):
            code, output, seconds = run(command, root, env)
            ok = code == expected
            failures += not ok
            print("[%d/%d] %s %s (exit %d, %.1f s)" % (index, len(examples),
                                                    "ok  " if ok else "FAIL", label, code, seconds),
                  flush=True)
            if not ok:
                print("    command: %s\n    expected exit %d; output (last 40 lines):" %
                      (command.replace("\n", "\n             "), expected))
                for line in output.splitlines()[-40:]:
                    print("    | " + line)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    print("%d of %d documented examples passed" % (len(examples) - failures, len(examples)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
