#!/usr/bin/env python3
"""Runs a command and writes what it prints to docs/results/NAME.md, stamped.

  scripts/write_results_page.py [--markdown] [--title TEXT] [--also-on-exit CODE] NAME -- COMMAND [ARG...]

The command's standard output is passed through to the terminal and becomes the
page's body: as it is with --markdown (the command prints Markdown tables), in a
fenced text block otherwise. Standard error is passed through and not recorded.
The stamp (scripts/results_stamp.py) records the command, the commit, the date
and the machine, and the command's exit code when it is not 0. The page is
written atomically, and only when the command exits 0 or with a code given by
--also-on-exit (a benchmark that reports a missed target still measured
something), so that a run that failed to start never replaces a page. The
wrapper exits with the command's code.
"""

import argparse
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import results_stamp  # noqa: E402


def main(argv):
    if "--" not in argv:
        sys.exit(__doc__)
    cut = argv.index("--")
    ap = argparse.ArgumentParser(usage=__doc__.split("\n")[2].strip())
    ap.add_argument("name", help="page name: docs/results/NAME.md")
    ap.add_argument("--markdown", action="store_true", help="the command prints Markdown: no fenced block")
    ap.add_argument("--title", default=None, help="page title (default: NAME)")
    ap.add_argument("--also-on-exit", type=int, action="append", default=[], metavar="CODE",
                    help="also write the page when the command exits with CODE (repeatable)")
    args = ap.parse_args(argv[:cut])
    command = argv[cut + 1:]
    if not command:
        sys.exit("write_results_page: no command after --")
    try:
        results_stamp.page_path(args.name)  # reject a bad name before running anything long
    except ValueError as e:
        sys.exit(f"write_results_page: {e}")
    out = []
    with subprocess.Popen(command, stdout=subprocess.PIPE, text=True, bufsize=1) as p:
        for line in p.stdout:
            sys.stdout.write(line)
            sys.stdout.flush()
            out.append(line)
    body = "".join(out)
    if p.returncode != 0 and p.returncode not in args.also_on_exit:
        print(f"write_results_page: {command[0]} exited {p.returncode}; docs/results/{args.name}.md left as it was",
              file=sys.stderr)
        return p.returncode
    if not args.markdown:
        body = "```text\n" + body.rstrip("\n") + "\n```\n"
    path = results_stamp.write_page(args.name, body, title=args.title, argv=command,
                                    exit_code=p.returncode if p.returncode else None)
    print(f"write_results_page: wrote {os.path.relpath(path)}", file=sys.stderr)
    return p.returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
