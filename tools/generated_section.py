"""A generated table between two markers of a documentation page: written by --update, held
to the page by --check (the ctest Docs.*IsGenerated), so a figure in docs/ is always what a
committed record gives and never typed. Used by tools/bench-table, tools/derived-widths and
tools/mutation-table."""
import sys


def shown(path, root):
    """A record's path as the page names it: relative to the checkout where it lies inside it
    (the same text on every machine), else as given."""
    return str(path.relative_to(root)) if path.is_absolute() and root in path.parents else str(path)


def place(target, begin, end, text, check, what, regenerate):
    """Writes `text` between `begin` and `end` of `target`, or with `check` only compares.
    Returns the exit status: 0 done or equal, 1 the page differs (with the command that
    regenerates it), 2 the page has no markers."""
    page = target.read_text()
    if begin not in page or end not in page:
        print("%s has no %s ... %s markers" % (target, begin, end), file=sys.stderr)
        return 2
    before, rest = page.split(begin, 1)
    old, after = rest.split(end, 1)
    if check:
        if old.strip() != text.strip():
            print("%s: the %s is not the one the committed records give; run %s" % (target, what, regenerate),
                  file=sys.stderr)
            return 1
        return 0
    target.write_text(before + begin + "\n" + text + end + after)
    return 0
