#!/usr/bin/env python3
"""The file-level import graph of src/, its cycles and its breaches of the layering.

Each file of src/ is a node; an edge A -> B says that A names an item B defines: through a `use`
(`use crate::...`, `use super::...`, `use self::...`, groups in braces expanded) or through a path
written in the code (`crate::x::y`, `super::x`, `steerbench::x` in the binary). A path is resolved
to the file of its longest module prefix, and an item a module only re-exports (`pub use
child::Item`, as src/model/mod.rs does for its children) to the file that defines it, so a facade
`mod.rs` does not make its children depend on each other. Comments and string literals are ignored;
`super` inside an inline module (`mod tests { ... }`) is the file's own module.

A module's own file (`mod.rs`, `lib.rs`) naming its descendants is containment, not an import,
and is not an edge: a module split across files by job keeps its type in `mod.rs` and the impl
blocks of each job in a child, which names the type back. Every other reference is an edge,
between siblings and cousins, and from a child to an ancestor's items.

Two checks, each failing the script (exit status 1) when anything is found:
- cycles: every strongly connected component of more than one file, with the edges inside it
  (file, line and path of each reference);
- layering: src/'s top-level modules depend one way, model <- solve <- experiment <- report <-
  cli/main; an edge from a lower layer to a higher one is listed.

Usage: python3 scripts/import_graph.py [--edges] [SRC_DIR]   (SRC_DIR defaults to src/ beside
scripts/; --edges prints every edge too).
"""

import re
import sys
from pathlib import Path

# Lower layers first: a file may name files of its own layer or lower ones only.
LAYERS = {"model": 0, "solve": 1, "experiment": 2, "report": 3, "cli": 4, "main": 4, "lib": 4}

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


def module_of(src: Path, file: Path) -> tuple:
    """The module path of a file: src/lib.rs is (), src/a/mod.rs and src/a.rs are ("a",)."""
    parts = list(file.relative_to(src).with_suffix("").parts)
    if parts == ["lib"]:
        return ()
    if parts == ["main"]:
        return ("<main>",)
    if parts[-1] == "mod":
        parts = parts[:-1]
    return tuple(parts)


def strip(text: str) -> str:
    """The text with comments and string and char literals blanked (newlines kept, so line
    numbers hold)."""
    out = []
    i, n = 0, len(text)

    def blank(s):
        return "".join(c if c == "\n" else " " for c in s)

    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(blank(text[i:j]))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(blank(text[i:j]))
            i = j
        elif re.match(r'(?<![A-Za-z0-9_])b?r#*"', text[i:i + 20]) and (
            i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")
        ):
            m = re.match(r'b?r(#*)"', text[i:])
            end = '"' + m.group(1)
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append(blank(text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(blank(text[i:j + 1]))
            i = j + 1
        elif c == "'":
            # A char literal ('a', '\n', '\u{..}') or a lifetime ('a): blank only the former.
            m = re.match(r"'(\\u\{[0-9a-fA-F]+\}|\\.|[^\\'])'", text[i:])
            if m:
                out.append(blank(m.group(0)))
                i += m.end()
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def expand(tree: str) -> list:
    """The paths of a use tree (`a::{b, c::{self, d as e}}`), each as (segments, alias)."""
    tree = re.sub(r"\s+", "", tree)
    paths = []

    def walk(prefix, s):
        # Split s at top-level commas.
        parts, depth, start = [], 0, 0
        for k, ch in enumerate(s):
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            elif ch == "," and depth == 0:
                parts.append(s[start:k])
                start = k + 1
        parts.append(s[start:])
        for part in parts:
            if not part:
                continue
            brace = part.find("{")
            if brace >= 0:
                head = [x for x in part[:brace].split("::") if x]
                walk(prefix + head, part[brace + 1:part.rindex("}")])
                continue
            segs = [x for x in part.split("::") if x]
            paths.append((prefix + segs, None))

    walk([], tree)
    return paths


USE = re.compile(r"\b(pub(?:\s*\([^)]*\))?\s+)?use\s+([^;]*);")
PATH = re.compile(r"(?<![A-Za-z0-9_:])((?:crate|super|self|steerbench)(?:\s*::\s*" + IDENT + r")+)")
MOD_OPEN = re.compile(r"\bmod\s+(" + IDENT + r")\s*\{")


def split_alias(tree: str) -> list:
    """expand() on a tree whose `x as y` renames are kept: returns (segments, name) where name is
    the name the path is bound to."""
    # Replace ` as ` with a marker before whitespace is removed.
    marked = re.sub(r"\s+as\s+", "@", tree)
    out = []
    for segs, _ in expand(marked):
        last = segs[-1]
        if "@" in last:
            real, alias = last.split("@", 1)
            segs = segs[:-1] + [real]
            out.append((segs, alias))
        else:
            out.append((segs, segs[-1]))
    return out


class File:
    def __init__(self, src, path):
        self.path = path
        self.rel = str(path.relative_to(src.parent))
        self.module = module_of(src, path)
        raw = path.read_text()
        self.text = strip(raw)
        self.line_starts = [0] + [m.end() for m in re.finditer("\n", self.text)]
        # Inline modules: spans (start, end, name) of `mod x { ... }` blocks.
        self.inline = []
        for m in MOD_OPEN.finditer(self.text):
            depth, j = 0, m.end() - 1
            while j < len(self.text):
                if self.text[j] == "{":
                    depth += 1
                elif self.text[j] == "}":
                    depth -= 1
                    if depth == 0:
                        break
                j += 1
            self.inline.append((m.start(), j, m.group(1)))
        # References: (offset, segments, binding name or None, is_public_use).
        self.uses = []
        use_spans = []
        for m in USE.finditer(self.text):
            use_spans.append((m.start(), m.end()))
            public = m.group(1) is not None
            for segs, name in split_alias(m.group(2)):
                self.uses.append((m.start(), segs, name, public))
        self.paths = []
        for m in PATH.finditer(self.text):
            if any(a <= m.start() < b for a, b in use_spans):
                continue
            segs = [s.strip() for s in m.group(1).split("::")]
            self.paths.append((m.start(), segs))

    def line(self, offset):
        lo, hi = 0, len(self.line_starts) - 1
        while lo < hi:
            mid = (lo + hi + 1) // 2
            if self.line_starts[mid] <= offset:
                lo = mid
            else:
                hi = mid - 1
        return lo + 1

    def scope(self, offset):
        """The module path at an offset: the file's module plus any inline modules around it."""
        inner = [name for a, b, name in sorted(self.inline) if a <= offset <= b]
        return self.module + tuple(inner)


class Graph:
    def __init__(self, src):
        self.src = src
        self.files = [File(src, p) for p in sorted(src.rglob("*.rs"))]
        self.by_module = {f.module: f for f in self.files}
        # Names a module binds by `use` (re-exported or, for its children, imported): module ->
        # {name: absolute segments}.
        self.reexports = {}
        # Glob imports (`use x::*`): module -> [absolute module paths].
        self.globs = {}
        for f in self.files:
            table = self.reexports.setdefault(f.module, {})
            for offset, segs, name, public in f.uses:
                absolute = self.absolute(f, offset, segs[:-1] if segs[-1] == "*" else segs)
                if absolute is None:
                    continue
                if segs[-1] == "*":
                    self.globs.setdefault(f.module, []).append(absolute)
                else:
                    table[name if segs[-1] != "self" else absolute[-1]] = absolute

    def absolute(self, f, offset, segs):
        """The absolute module path (from the crate root) of a path written at `offset` of `f`,
        or None for an external crate's path."""
        scope = list(f.scope(offset))
        segs = list(segs)
        head = segs[0]
        if head == "crate" or (head == "steerbench" and f.module == ("<main>",)):
            return tuple(segs[1:])
        if head == "steerbench":
            return None
        if (head not in ("super", "self") and tuple(scope) + (head,) in self.by_module):
            # A 2018-edition path relative to the current module (`use child::Item`).
            return tuple(scope) + tuple(segs)
        if head in ("super", "self"):
            base = scope
            while segs and segs[0] in ("super", "self"):
                if segs[0] == "super":
                    base = base[:-1]
                segs = segs[1:]
            return tuple(base) + tuple(segs)
        return None

    def resolve(self, path, seen=()):
        """The file defining what an absolute path names: its longest module prefix's file, or,
        when that module only re-exports the item, the file the re-export names."""
        path = tuple(s for s in path if s != "self")
        for k in range(len(path), -1, -1):
            module = path[:k]
            if module in self.by_module:
                rest = path[k:]
                if rest:
                    target = self.reexports.get(module, {}).get(rest[0])
                    if target is not None and (module, rest[0]) not in seen:
                        return self.resolve(target + rest[1:], seen + ((module, rest[0]),))
                    if not self.defines(self.by_module[module], rest[0]):
                        # An item a glob import brings in: the file of the glob's module that
                        # defines it.
                        for glob in self.globs.get(module, []):
                            source = self.resolve(glob)
                            if source is not None and self.defines(source, rest[0]):
                                return source
                return self.by_module[module]
        return None

    @staticmethod
    def defines(f, name):
        """True when the file declares an item `name` (fn, type, trait, const, static, module)."""
        pattern = (
            r"\b(?:fn|struct|enum|union|trait|type|const|static|mod|macro_rules!)\s+"
            + re.escape(name)
            + r"\b"
        )
        return re.search(pattern, f.text) is not None

    def edges(self):
        """(from, to) -> [(line, path text)]."""
        out = {}
        for f in self.files:
            refs = [(o, s) for o, s, _, _ in f.uses] + f.paths
            for offset, segs in refs:
                if segs[-1] == "*":
                    segs = segs[:-1]
                absolute = self.absolute(f, offset, segs)
                if absolute is None:
                    continue
                target = self.resolve(absolute)
                if target is None or target is f:
                    continue
                if target.module[: len(f.module)] == f.module and f.module != ("<main>",):
                    # A module's own file naming its children (declaring, re-exporting or using
                    # them): containment, not an import.
                    continue
                out.setdefault((f.rel, target.rel), []).append((f.line(offset), "::".join(segs)))
        return out


def cycles(nodes, edges):
    """Strongly connected components of more than one node (Tarjan)."""
    succ = {n: [] for n in nodes}
    for a, b in edges:
        succ[a].append(b)
    index, low, stack, on, comps = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        work = [(v, iter(succ[v]))]
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        while work:
            node, it = work[-1]
            advanced = False
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(succ[w])))
                    advanced = True
                    break
                if w in on:
                    low[node] = min(low[node], index[w])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == node:
                        break
                if len(comp) > 1:
                    comps.append(sorted(comp))

    for n in sorted(nodes):
        if n not in index:
            visit(n)
    return sorted(comps)


def layer(rel):
    parts = Path(rel).parts  # ("src", top, ...)
    top = Path(parts[1]).stem
    return LAYERS.get(top)


def main(argv):
    show_edges = "--edges" in argv
    args = [a for a in argv if a != "--edges"]
    src = Path(args[0]) if args else Path(__file__).resolve().parent.parent / "src"
    graph = Graph(src)
    edges = graph.edges()
    nodes = [f.rel for f in graph.files]
    if show_edges:
        for (a, b), refs in sorted(edges.items()):
            print(f"{a} -> {b}  ({', '.join(f'{l}: {p}' for l, p in refs[:3])})")
    failed = False
    comps = cycles(nodes, edges)
    for comp in comps:
        failed = True
        print(f"cycle: {' <-> '.join(comp)}")
        for (a, b), refs in sorted(edges.items()):
            if a in comp and b in comp:
                where = ", ".join(f"line {l} {p}" for l, p in refs)
                print(f"  {a} -> {b}: {where}")
    breaches = [
        (a, b, refs)
        for (a, b), refs in sorted(edges.items())
        if layer(a) is not None and layer(b) is not None and layer(a) < layer(b)
    ]
    for a, b, refs in breaches:
        failed = True
        where = ", ".join(f"line {l} {p}" for l, p in refs)
        print(f"layering: {a} -> {b} (model <- solve <- experiment <- report <- cli): {where}")
    print(
        f"import graph of {src}: {len(nodes)} files, {len(edges)} edges, {len(comps)} cycle(s), "
        f"{len(breaches)} layering breach(es)"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
