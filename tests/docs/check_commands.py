#!/usr/bin/python3
"""Every shaderconf command the README and the guides show exists in the built tool.

Each `shaderconf SUB [SUB2] --option ...` in a code block (fenced or indented) or an inline code
span of the given Markdown files is held to the tool's live --help: SUB must be one of its subcommands, SUB2
(where SUB has subcommands of its own: `baseline update`, `history list`) one of SUB's, and
each -o/--option one that the (sub)command lists. Each `tools/bootstrap CMD` must be one of
the bootstrap's commands. The help is read from the built tool at every run, so an option
documented before it is merged fails here until it exists, and then passes.

With --reference PAGE, that page (docs/command-line.md) must also show every subcommand in a
command and name every option of every --help: an option added to the tool without a line in
the reference fails.
"""
import argparse
import functools
import re
import shlex
import subprocess
import sys

# The tool's name at the start of a command: shaderconf, build/tools/shaderconf, bin/shaderconf,
# or a consumer's own build of it (build/consumer-shaderconf). shaderconf-golden is another tool.
TOOL_WORD = re.compile(r"^(?:.*/)?(?:[\w.]+-)?shaderconf$")
FENCE = re.compile(r"^\s*(```+|~~~+)")
SPAN = re.compile(r"(`+)(.+?)\1")
SEPARATORS = re.compile(r"&&|\|\||;|\s\|\s")


@functools.lru_cache(maxsize=None)
def help_of(tool, words):
    out = subprocess.run([tool] + list(words) + ["--help"], capture_output=True, text=True)
    return out.returncode, out.stdout + out.stderr


def parse_help(text):
    """(option names, subcommand names) of one --help output (CLI11's layout)."""
    options, subs, section = set(), [], ""
    for line in text.splitlines():
        if re.match(r"^\S.*:$", line):
            section = line[:-1]
            continue
        m = re.match(r"^  (-\S+)", line)
        if m and section == "Options":
            options.update(n for n in m.group(1).split(",") if n.startswith("-"))
        m = re.match(r"^  ([a-z][\w-]*)\s", line)
        if m and section == "Subcommands":
            subs.append(m.group(1))
    return options, subs


def commands_in(path):
    """(line number, text, from a code span) of every candidate command line of a Markdown file."""
    out, fenced, pending, indented = [], False, None, False
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    for n, line in enumerate(lines, 1):
        if FENCE.match(line):
            if pending:
                out.append(pending)
                pending = None
            fenced = not fenced
            continue
        if fenced:
            stripped = line.strip()
            # A synopsis continues on indented lines that start with an option or a bracket,
            # a shell command after a trailing backslash.
            if pending and (pending[1].endswith("\\") or re.match(r"^(\[|--?\w)", stripped)):
                pending = (pending[0], pending[1].rstrip("\\") + " " + stripped, False)
                continue
            if pending:
                out.append(pending)
            pending = (n, stripped, False)
        elif re.match(r"^( {4,}|\t)\S", line) and (indented or not lines[n - 2].strip() if n > 1 else True):
            # An indented code block (docs/ci.md writes its commands so): a command line, or the
            # continuation of one after a trailing backslash.
            stripped = line.strip()
            if pending and pending[1].endswith("\\"):
                pending = (pending[0], pending[1].rstrip("\\") + " " + stripped, False)
            else:
                if pending:
                    out.append(pending)
                pending = (n, stripped, False)
            indented = True
            continue
        else:
            for m in SPAN.finditer(line):
                out.append((n, m.group(2).strip(), True))
        if pending and not fenced:
            out.append(pending)
            pending = None
        indented = False
    if pending:
        out.append(pending)
    return out


def command_start(words):
    """Index of the command word after what only wraps it: `A=B`, `time`, `exec`, `sudo`,
    `flock LOCK` (`flock /tmp/sc-build.lock build/tools/shaderconf run`). A tool's name elsewhere
    (`cmake --build build --target shaderconf`) is an argument, not a command."""
    i = 0
    while i < len(words):
        if re.match(r"^[A-Za-z_]\w*=", words[i]) or words[i] in ("time", "exec", "sudo", "nice"):
            i += 1
        elif words[i] == "flock":
            i += 2
        else:
            break
    return i


def placeholder(word):
    return word.startswith("<") or word.startswith("...") or re.match(r"^[A-Z][A-Z0-9_.]*$", word) is not None


def option_name(word):
    """`--history` of `[--history`, `--device=X`, `--reference port|derived]`; None if no option."""
    w = word.strip("[](),")
    if not re.match(r"^--?[A-Za-z]", w):
        return None
    return re.split(r"[=\[\]|]", w)[0]


class Checker:
    def __init__(self, tool, bootstrap):
        self.tool = tool
        self.problems = []
        self.checked = 0
        self.seen = {}  # file -> the (sub, sub2) its commands show, for the reference's completeness
        rc, text = help_of(tool, ())
        if rc != 0:
            raise SystemExit(f"{tool} --help failed ({rc}):\n{text}")
        self.global_options, self.subs = parse_help(text)
        with open(bootstrap, encoding="utf-8") as f:
            self.bootstrap_cmds = set(re.findall(r"^  ([a-z]+)\)", f.read(), re.M))

    def check(self, where, text, span):
        for command in SEPARATORS.split(text):
            if "shaderconf" not in command and "bootstrap" not in command:
                continue
            try:
                words = shlex.split(command, comments=True)
            except ValueError:
                # Prose or output inside a block; a command the docs show always splits.
                if not span and re.search(r"(^|[\s/])shaderconf\s", command):
                    self.problems.append(f"{where}: cannot split `{command.strip()}`")
                continue
            i = command_start(words)
            if i >= len(words):
                continue
            w = words[i]
            # A lone `tools/bootstrap` in prose is the script's name, not a command.
            if w.endswith("tools/bootstrap") and (not span or len(words) > i + 1):
                self.checked += 1
                if i + 1 >= len(words) or words[i + 1] not in self.bootstrap_cmds:
                    self.problems.append(f"{where}: `{command.strip()}`: bootstrap has no command "
                                         f"{words[i + 1:i + 2]} (it has {sorted(self.bootstrap_cmds)})")
            elif TOOL_WORD.match(w):
                self.check_tool(where, command.strip(), words[i + 1:])

    def check_tool(self, where, command, args):
        self.checked += 1
        # Global options first (-C DIR), then the subcommand.
        j, sub = 0, None
        while j < len(args):
            name = option_name(args[j])
            if name is None:
                break
            if name not in self.global_options:
                self.problems.append(f"{where}: `{command}`: shaderconf takes no option {name} before a subcommand")
            j += 2 if name == "-C" else 1
        if j >= len(args):
            return
        word = args[j].strip("[]")
        if placeholder(word):
            return
        if word not in self.subs:
            self.problems.append(f"{where}: `{command}`: shaderconf has no subcommand {word!r} (it has {self.subs})")
            return
        sub = (word,)
        options, subsubs = parse_help(help_of(self.tool, sub)[1])
        rest = args[j + 1:]
        if subsubs:
            for k, w in enumerate(rest):
                if w in subsubs:
                    sub = sub + (w,)
                    inner, _ = parse_help(help_of(self.tool, sub)[1])
                    # Options before SUB2 belong to SUB (history --history DB list), after it to SUB2.
                    self.check_options(where, command, sub[:1], options, rest[:k])
                    self.check_options(where, command, sub, inner, rest[k + 1:])
                    break
            else:
                self.check_options(where, command, sub, options, rest)
        else:
            self.check_options(where, command, sub, options, rest)
        self.seen.setdefault(where.rsplit(":", 1)[0], set()).add(sub)

    def check_options(self, where, command, sub, options, words):
        for w in words:
            name = option_name(w)
            if name and name not in options:
                self.problems.append(f"{where}: `{command}`: `shaderconf {' '.join(sub)}` takes no option {name}")

    def check_reference(self, page):
        """The reference shows every subcommand and names every option the tool has."""
        with open(page, encoding="utf-8") as f:
            text = f.read()
        wanted = [()]
        for s in self.subs:
            wanted.append((s,))
            wanted += [(s, t) for t in parse_help(help_of(self.tool, (s,))[1])[1]]
        for sub in wanted:
            options, subsubs = parse_help(help_of(self.tool, sub)[1])
            if sub and sub not in self.seen.get(page, set()) and not subsubs:
                self.problems.append(f"{page}: shows no `shaderconf {' '.join(sub)}` command; add its synopsis")
            for name in sorted(options - {"-h", "--help"}):
                if not re.search(r"(?<![\w-])" + re.escape(name) + r"(?![\w-])", text):
                    self.problems.append(f"{page}: names no {name} of `shaderconf {' '.join(sub)}`; "
                                         f"add it (its --help: {option_line(help_of(self.tool, sub)[1], name)!r})")


def option_line(text, name):
    for line in text.splitlines():
        m = re.match(r"^  (-\S+)", line)
        if m and name in m.group(1).split(","):
            return line.strip()
    return name


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tool", required=True)
    ap.add_argument("--bootstrap", required=True)
    ap.add_argument("--reference", help="the command-line reference page, which must name every option")
    ap.add_argument("--expect-problem", action="append", default=[],
                    help="a planted mistake: exit 0 only when a problem names each of these")
    ap.add_argument("files", nargs="+")
    args = ap.parse_args()
    c = Checker(args.tool, args.bootstrap)
    for path in args.files:
        for n, text, span in commands_in(path):
            c.check(f"{path}:{n}", text, span)
    if args.reference:
        c.check_reference(args.reference)
    for p in c.problems:
        print(p)
    if args.expect_problem:
        missed = [e for e in args.expect_problem if not any(e in p for p in c.problems)]
        for m in missed:
            print(f"the planted mistake {m!r} was not caught")
        return 1 if missed else 0
    if c.checked == 0:
        print("no shaderconf or bootstrap command found")
        return 1
    if c.problems:
        return 1
    print(f"{len(args.files)} files, {c.checked} commands checked against {args.tool} --help")
    return 0


if __name__ == "__main__":
    sys.exit(main())
