"""The TextMate grammar (editors/vscode/syntaxes/tdl.tmLanguage.json) run by a small TextMate
tokenizer: every shipped diagram and every example of the language reference is highlighted with
every character inside a token, no character illegal and no region left open; a few lines get
the scopes an editor should show; the grammar's keywords and built-ins are the compiler's.

The tokenizer follows TextMate's rule (as vscode-textmate does): at each position, of the current
rule's patterns (and its end, which wins a tie) the match that starts first is taken, the first
listed among equals; begin/end regions span lines. Python's re reads the grammar's expressions,
which keep to the syntax Oniguruma shares with it.

Usage: grammar_test.py SOURCE_DIR
"""
import json
import pathlib
import re
import sys

SOURCE = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
GRAMMAR = json.loads((SOURCE / "editors/vscode/syntaxes/tdl.tmLanguage.json").read_text())


class Tokenizer:
    def __init__(self, grammar):
        self.grammar = grammar
        self.cache = {}

    def regex(self, text):
        if text not in self.cache:
            self.cache[text] = re.compile(text)
        return self.cache[text]

    def expand(self, patterns):
        out = []
        for p in patterns:
            if "include" in p:
                ref = p["include"]
                out += self.expand(self.grammar["patterns"] if ref == "$self" else [self.grammar["repository"][ref[1:]]])
            elif "match" in p or "begin" in p:
                out.append(p)
            else:
                out += self.expand(p.get("patterns", []))
        return out

    def line(self, text, stack, scopes, matched):
        """Scopes for each character of one line; `stack` (open begin/end rules) carries over."""
        pos = 0
        while pos <= len(text):
            patterns = self.expand(stack[-1]["patterns"] if stack else self.grammar["patterns"])
            best = None
            if stack:
                m = self.regex(stack[-1]["end"]).search(text, pos)
                if m:
                    best = (m.start(), m, "end")
            for rule in patterns:
                m = self.regex(rule.get("match") or rule["begin"]).search(text, pos)
                if m and (best is None or m.start() < best[0]):
                    best = (m.start(), m, rule)
            if best is None:
                return
            _, m, rule = best
            outer = [r.get("name") for r in stack if r.get("name")]
            if rule == "end":
                closing = stack.pop()
                self.mark(m, outer, closing.get("endCaptures", {}), None, scopes, matched)
            else:
                self.mark(m, outer + ([rule["name"]] if "name" in rule and "begin" in rule else []),
                          rule.get("captures", rule.get("beginCaptures", {})), rule.get("name") if "match" in rule else None,
                          scopes, matched)
                if "begin" in rule:
                    stack.append(rule)
            pos = m.end() if m.end() > pos else pos + 1

    @staticmethod
    def mark(m, outer, captures, name, scopes, matched):
        for i in range(m.start(), m.end()):
            scopes[i] = list(outer) + ([name] if name else [])
            matched[i] = matched[i] or bool(name)
        for group, capture in captures.items():
            g = int(group)
            if m.group(g) is None:
                continue
            for i in range(m.start(g), m.end(g)):
                scopes[i] = scopes[i] + [capture["name"]]
                matched[i] = True

    def text(self, text):
        """[(line, scopes per character, matched per character)], and the rules left open."""
        stack, out = [], []
        for line in text.split("\n"):
            scopes, matched = [[r.get("name") for r in stack if r.get("name")] for _ in line], [False] * len(line)
            self.line(line, stack, scopes, matched)
            out.append((line, scopes, matched))
        return out, stack


def shipped():
    for folder in ("diagrams", "examples"):
        for path in sorted((SOURCE / folder).rglob("*.tdl")):
            yield str(path.relative_to(SOURCE)), path.read_text()
    doc = (SOURCE / "docs/LANGUAGE.md").read_text()
    for i, block in enumerate(re.findall(r"```tdl\n(.*?)```", doc, re.S), 1):
        yield f"docs/LANGUAGE.md example {i}", block


def scopes_of(tokenizer, text, word, occurrence=0):
    """The scopes of the first character of the `occurrence`-th `word` in a one-line text."""
    lines, _ = tokenizer.text(text)
    line, scopes, _ = lines[0]
    at = [m.start() for m in re.finditer(re.escape(word), line)][occurrence]
    return scopes[at]


def main():
    tokenizer = Tokenizer(GRAMMAR)
    failures = []
    count = 0
    for name, text in shipped():
        count += 1
        lines, stack = tokenizer.text(text)
        for n, (line, scopes, matched) in enumerate(lines, 1):
            for c, ch in enumerate(line):
                if ch.isspace():
                    continue
                if not matched[c]:
                    failures.append(f"{name}:{n}:{c + 1}: '{ch}' is in no token: {line}")
                elif any(s.startswith("invalid") for s in scopes[c]):
                    failures.append(f"{name}:{n}:{c + 1}: '{ch}' is highlighted as illegal: {line}")
        if stack:
            failures.append(f"{name}: regions left open at the end: {[r.get('name') for r in stack]}")
    if count < 40:
        failures.append(f"only {count} diagrams found")

    # What an editor shows, on lines written out by hand.
    expected = [
        ("X, E = znn(A, eye(2), initial = zeros(2, 2))  # a note", "X", "variable.other.definition.tdl"),
        ("X, E = znn(A, eye(2), initial = zeros(2, 2))  # a note", "znn", "entity.name.function.call.tdl"),
        ("X, E = znn(A, eye(2), initial = zeros(2, 2))  # a note", "eye", "support.function.builtin.tdl"),
        ("X, E = znn(A, eye(2), initial = zeros(2, 2))  # a note", "initial", "variable.parameter.tdl"),
        ("X, E = znn(A, eye(2), initial = zeros(2, 2))  # a note", "2", "constant.numeric.tdl"),
        ("X, E = znn(A, eye(2), initial = zeros(2, 2))  # a note", "# a note", "comment.line.number-sign.tdl"),
        ("X, E = znn(A, eye(2), initial = zeros(2, 2))  # a note", "A", "meta.parens.tdl"),
        ("subsystem znn(M, B; gain = 5) -> (X, E)", "subsystem", "keyword.control.subsystem.tdl"),
        ("subsystem znn(M, B; gain = 5) -> (X, E)", "znn", "entity.name.function.subsystem.tdl"),
        ("subsystem znn(M, B; gain = 5) -> (X, E)", "->", "keyword.operator.tdl"),
        ("param kappa = 5e-1", "kappa", "variable.other.constant.param.tdl"),
        ("param kappa = 5e-1", "5e-1", "constant.numeric.tdl"),
        ("log X, norm(E) as J", "log", "keyword.control.log.tdl"),
        ("log X, norm(E) as J", "as", "keyword.control.tdl"),
        ("y = log(t) + Z.E", "log", "entity.name.function.call.tdl"),
        ("y = log(t) + Z.E", "t", "variable.language.time.tdl"),
        ("y = log(t) + Z.E", "E", "variable.other.member.tdl"),
        ("m = [1 2; 3 4].*M'", ".*", "keyword.operator.tdl"),
        ("m = [1 2; 3 4].*M'", "[", "punctuation.section.brackets.begin.tdl"),
        ("m = [1 2; 3 4].*M'", "2", "meta.matrix.tdl"),
        ("m = [1 2; 3 4].*M'", "'", "keyword.operator.tdl"),
        ("simulate stop = 10, solver = ode4", "simulate", "keyword.control.tdl"),
        ("simulate stop = 10, solver = ode4", "solver", "variable.parameter.tdl"),
        ("r = solve(M, b, method = \"klu\")", "\"klu\"", "string.quoted.double.tdl"),
        ("y = a + ...  the rest", "...", "punctuation.separator.continuation.line.tdl"),
        ("y = a + ...  the rest", "the rest", "comment.line.continuation.tdl"),
    ]
    for text, word, scope in expected:
        got = scopes_of(tokenizer, text, word)
        if scope not in got:
            failures.append(f"'{word}' in '{text}': expected {scope}, got {got}")
    # A line with an unclosed bracket leaves its region open; a stray character is illegal.
    _, stack = tokenizer.text("m = [1, 2\n")
    if [r.get("name") for r in stack] != ["meta.matrix.tdl"]:
        failures.append(f"an unclosed [ should leave meta.matrix.tdl open, left {stack}")
    if not any(s.startswith("invalid") for s in scopes_of(tokenizer, "x = 1 @ 2", "@")):
        failures.append("'@' should be illegal")

    # The grammar's keywords and built-ins are the compiler's.
    lexer = (SOURCE / "core/language/lexer.hpp").read_text()
    keywords = set(re.findall(r'"(\w+)"', re.search(r"keywords\{([^}]*)\}", lexer).group(1)))
    grammar_keywords = set(re.search(r"\(\?:([\w|]+)\)", GRAMMAR["repository"]["keyword"]["match"]).group(1).split("|"))
    if keywords != grammar_keywords:
        failures.append(f"keywords: the lexer has {sorted(keywords)}, the grammar {sorted(grammar_keywords)}")
    builtins_hpp = (SOURCE / "core/language/builtins.hpp").read_text()
    builtins = set(re.findall(r'^\s*\{"(\w+)", "', builtins_hpp, re.M))
    grammar_builtins = set(re.search(r"\(\?:([\w|]+)\)", GRAMMAR["repository"]["builtin"]["match"]).group(1).split("|"))
    if builtins != grammar_builtins or not builtins:
        failures.append(f"built-ins: the compiler has {sorted(builtins)}, the grammar {sorted(grammar_builtins)}")

    for f in failures:
        print(f)
    print(f"{count} diagrams highlighted; {len(expected)} scopes checked; {len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
