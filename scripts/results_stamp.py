#!/usr/bin/env python3
"""The stamp every page of docs/results/ carries, and an atomic page writer.

A measured figure is re-measured by re-running the script that printed it, never
retyped. So every results page says which command produced it, from which commit
(``-dirty`` when the working tree had uncommitted changes), when (UTC) and on
what machine (CPU model, cores, memory): without these a number cannot be
compared with the next run. Standard library only.

    import results_stamp
    results_stamp.write_page("sbc", body_markdown)   # docs/results/sbc.md

``python3 scripts/results_stamp.py`` prints the stamp of the current machine.
"""

import datetime
import os
import shlex
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS_DIR = os.path.join(REPO, "docs", "results")


def _git(*args):
    try:
        p = subprocess.run(["git", "-C", REPO, *args], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                           text=True, check=False)
    except OSError:
        return None
    return p.stdout.strip() if p.returncode == 0 else None


def git_commit():
    """Short commit of HEAD, with ``-dirty`` if tracked files differ from it; ``unknown`` outside git."""
    head = _git("rev-parse", "--short", "HEAD")
    if head is None:
        return "unknown"
    status = _git("status", "--porcelain", "--untracked-files=no")
    return head + ("-dirty" if status else "")


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def memory_gib():
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    return int(line.split()[1]) / (1024 * 1024)
    except (OSError, ValueError, IndexError):
        pass
    return None


def machine():
    """One line: CPU model, logical cores, memory."""
    mem = memory_gib()
    mem_txt = f"{mem:.1f} GiB" if mem is not None else "unknown memory"
    return f"{cpu_model()}, {os.cpu_count() or '?'} logical cores, {mem_txt}"


def command_line(argv=None):
    """The command as it can be typed again (shell-quoted)."""
    return " ".join(shlex.quote(a) for a in (sys.argv if argv is None else argv))


def stamp(argv=None, exit_code=None):
    """The stamp block (Markdown) that opens a results page."""
    utc = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "<!-- Written by a script (see docs/results/README.md); edits are lost on the next run. -->",
        "",
        "| | |",
        "|---|---|",
        f"| command | `{command_line(argv).replace('|', chr(92) + '|')}` |",
        f"| commit | `{git_commit()}` |",
        f"| date | {utc} |",
        f"| machine | {machine()} |",
    ]
    if exit_code is not None:
        lines.append(f"| exit code | {exit_code} |")
    return "\n".join(lines) + "\n"


def page_path(name):
    if not name or "/" in name or name.startswith("."):
        raise ValueError(f"results page name must be a plain file name, not {name!r}")
    return os.path.join(RESULTS_DIR, name if name.endswith(".md") else name + ".md")


def write_atomically(path, text):
    """Writes text to path through a temporary file in the same folder and a rename."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", dir=folder)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def run_tool(cmd, failures):
    """Runs one tool command; a failure is appended to failures as (command, exit code, stderr tail)."""
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        failures.append((" ".join(cmd), p.returncode, p.stderr.strip()[-400:]))
        return False
    return True


def publish(name, body, failures, out_dir, title, results_page):
    """A study script's ending: its failed runs appended, the body written to OUT_DIR/<name>.md and
    printed, and with results_page also docs/results/<name>.md (stamped)."""
    if failures:
        body += "\n\n## Failed runs\n\n" + "\n".join(f"- `{c}` (exit {rc}): {e}" for c, rc, e in failures)
    with open(os.path.join(out_dir, name + ".md"), "w") as f:
        f.write(body + "\n")
    print(body)
    if results_page:
        print("wrote", write_page(name, body, title=title))


def write_page(name, body, title=None, argv=None, exit_code=None):
    """Writes docs/results/<name>.md: a title, the stamp, then body (Markdown). Returns the path."""
    path = page_path(name)
    head = f"# {title or name}\n\n"
    write_atomically(path, head + stamp(argv, exit_code) + "\n" + body.rstrip("\n") + "\n")
    return path


if __name__ == "__main__":
    print(stamp())
