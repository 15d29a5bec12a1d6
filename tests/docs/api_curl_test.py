#!/usr/bin/env python3
"""docs/api.md cannot rot: every shell block of it runs, in order, in one bash against a fresh
fftuned, and every answer the doc shows is compared with the one the daemon gives.

    FFTUNED=build/release/server/fftuned python3 tests/docs/api_curl_test.py [docs/api.md] [-v] [--keep]

Python 3 standard library only (plus bash, curl and jq, which the doc's blocks use). ctest runs
it as docs.api_curl with FFTUNED set.

The convention (the comment at the top of docs/api.md says the same):

- A fenced block whose info string is `sh` or `bash` runs. `sh norun` marks one that does not
  (another host, a command that never returns): it is skipped, and the test says so.
- The blocks run in document order in one bash process, so a variable a block sets (an id read
  from an answer: `axis=$(curl … | jq .id)`) is there for the blocks after it. The working
  directory is a fresh scratch directory; files a block writes (trial.csv, bode.png) are there
  for the blocks after it, and run7.mat is there from the start: the file a lab's script saved,
  with the lab's own variable names (write_lab_mat). The doc's base URL http://127.0.0.1:8080
  becomes the test daemon's; `fftuned` is the binary under test and FFTUNE_STORAGE the daemon's
  storage.
- A block fails when a command in it fails (bash's ERR trap, with pipefail: a curl that cannot
  connect, a jq that gets no JSON), when curl gets a 4xx/5xx answer that its shown answer does
  not name (a `"status": 422` in the JSON or a status line), or when it prints anything and the
  doc shows no answer for it.
- A ```json or ```text block right after a shell block (nothing but blank lines between) is that
  block's answer: what the block prints, item by item, in order. An item is a JSON value (an
  object, an array, or a line that is one JSON value), an HTTP head (a status line `HTTP/1.1 200 OK`
  and its header lines, as `curl -i` or `-D -` print it, up to the blank line) or a text line.
  - A JSON object matches when every field the doc lists is there with the value shown (the doc
    may leave fields out, and may say so with a field "…": "…"); an array has the elements
    shown, in order.
  - `"…"` matches any value; a string with `…` in it matches strings made of its parts in that
    order, with anything in place of each `…` ("fftune_…" matches every token).
  - A number matches to the precision it is written with: half a unit of its last digit, so
    4.9 matches 4.93 but not 5.1, 2.3e-9 matches 2.29e-9, 935 matches 935.
  - In an array, and among a block's items, a `…` element (a line `…` in a text block) stands for
    any number of elements or items, none included.
  - A text line matches with runs of blanks taken as one blank, `…` as above; a status line as a
    text line, and every header line the doc shows must be among the answer's headers (names in
    any case).
On a failure the test prints the block with its lines in docs/api.md, the answer the doc shows,
the answer the daemon gave and where they first differ; it runs every block and fails at the end.
A number that matches but lies within a fifth of its precision's edge gets a note (show it with
another digit, or the next compiler's rounding fails the test).
"""
from __future__ import annotations

import json
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Any, List, Optional, Tuple

DOC_BASE = "http://127.0.0.1:8080"  # the base URL the doc's blocks use
ELLIPSIS = "…"
NEAR_EDGE: List[str] = []  # numbers that match, but only just (see match_value)
DOCTEST_BASE: List[str] = []  # the test daemon's base URL, to print commands as the doc has them
BLOCK_TIMEOUT_S = 120.0
SKIP = 77  # ctest's SKIP_RETURN_CODE


# --- the document ---------------------------------------------------------------------------------

class Block:
    def __init__(self, lang: str, flags: List[str], line: int, text: str, end: int):
        self.lang, self.flags, self.line, self.text, self.end = lang, flags, line, text, end
        self.answer: Optional["Block"] = None  # the ```json/```text block that follows it

    @property
    def shell(self) -> bool:
        return self.lang in ("sh", "bash")

    @property
    def runs(self) -> bool:
        return self.shell and "norun" not in self.flags


def parse_doc(path: str) -> List[Block]:
    """The fenced blocks of a Markdown file, each with the line of its opening fence (1-based)."""
    lines = open(path, encoding="utf-8").read().split("\n")
    blocks: List[Block] = []
    i = 0
    last_end = -10  # line index of the previous closing fence
    while i < len(lines):
        m = re.match(r"^(`{3,}|~{3,})\s*(.*)$", lines[i])
        if not m:
            i += 1
            continue
        fence, info = m.group(1), m.group(2).split()
        start = i
        i += 1
        body = []
        while i < len(lines) and not re.match(r"^%s{%d,}\s*$" % (re.escape(fence[0]), len(fence)), lines[i]):
            body.append(lines[i])
            i += 1
        if i >= len(lines):
            raise SystemExit("%s:%d: a fenced block that is never closed" % (path, start + 1))
        block = Block(info[0] if info else "", info[1:], start + 1, "\n".join(body) + "\n", i + 1)
        between = lines[last_end + 1:start]
        if blocks and blocks[-1].shell and block.lang in ("json", "text") and all(not s.strip() for s in between):
            blocks[-1].answer = block
        if block.shell:
            unknown = [f for f in block.flags if f != "norun"]
            if unknown:
                raise SystemExit("%s:%d: unknown flag %s after ```%s (only norun is known)" % (path, start + 1, unknown[0], block.lang))
        blocks.append(block)
        last_end = i
        i += 1
    return blocks


# --- items: what a block prints, and what the doc shows --------------------------------------------

class Num:
    """A number of the doc's answer, with the precision it is written with."""

    def __init__(self, text: str):
        self.text = text
        self.value = float(text)
        m = re.fullmatch(r"-?\d+(?:\.(\d+))?(?:[eE]([+-]?\d+))?", text)
        decimals = len(m.group(1) or "") if m else 0
        exponent = int(m.group(2) or 0) if m else 0
        self.tol = 0.5 * 10.0 ** (exponent - decimals)

    def matches(self, x: float) -> bool:
        return abs(x - self.value) <= self.tol * (1 + 1e-9)

    def __repr__(self):
        return self.text


class Item:
    def __init__(self, kind: str, value: Any, text: str, line: int):
        self.kind, self.value, self.text = kind, value, text  # kind: json | head | text
        self.line = line  # its first line in the text it came from (0-based)
        self.where = ""  # for the doc's items: " (docs/api.md:N)"


def items_of(text: str, doc: bool) -> List[Item]:
    """Splits output (or the doc's answer) into JSON values, HTTP heads and text lines."""
    decoder = json.JSONDecoder(parse_float=Num, parse_int=Num) if doc else json.JSONDecoder()
    out: List[Item] = []
    text = text.replace("\r\n", "\n")
    pos = 0
    n = len(text)
    while pos < n:
        while pos < n and text[pos] in " \t\n":
            pos += 1
        if pos >= n:
            break
        eol = text.find("\n", pos)
        eol = n if eol < 0 else eol
        line = text[pos:eol]
        start = pos
        if re.match(r"HTTP/[0-9.]+ \d{3}", line):
            head = [line.strip()]
            pos = eol + 1
            while pos < n:
                eol = text.find("\n", pos)
                eol = n if eol < 0 else eol
                if not text[pos:eol].strip():
                    break
                head.append(text[pos:eol].strip())
                pos = eol + 1
            out.append(Item("head", head, "\n".join(head), text.count("\n", 0, start)))
            continue
        if text[pos] in "{[\"":
            try:
                value, end = decoder.raw_decode(text, pos)
                out.append(Item("json", value, text[pos:end], text.count("\n", 0, start)))
                pos = end
                continue
            except ValueError:
                pass
        else:
            try:
                value = decoder.decode(line)
                out.append(Item("json", value, line, text.count("\n", 0, start)))
                pos = eol + 1
                continue
            except ValueError:
                pass
        out.append(Item("text", line.strip(), line, text.count("\n", 0, start)))
        pos = eol + 1
    return out


# --- matching ---------------------------------------------------------------------------------------

def is_wild(x: Any) -> bool:
    return isinstance(x, str) and x == ELLIPSIS


def match_string(pattern: str, s: str) -> bool:
    if ELLIPSIS not in pattern:
        return pattern == s
    parts = pattern.split(ELLIPSIS)
    if not s.startswith(parts[0]):
        return False
    at = len(parts[0])
    for p in parts[1:-1]:
        k = s.find(p, at)
        if k < 0:
            return False
        at = k + len(p)
    return s.endswith(parts[-1]) and len(s) - len(parts[-1]) >= at


def short(x: Any, limit: int = 160) -> str:
    s = json.dumps(x, ensure_ascii=False, default=repr) if not isinstance(x, str) else json.dumps(x, ensure_ascii=False)
    return s if len(s) <= limit else s[:limit] + " …(%d characters)" % len(s)


def match_value(exp: Any, act: Any, path: str) -> Optional[str]:
    """None when act is what the doc shows, else where and how it differs."""
    if is_wild(exp):
        return None
    if isinstance(exp, Num):
        if isinstance(act, bool) or not isinstance(act, (int, float)):
            return "%s: the doc shows the number %s, the daemon answered %s" % (path, exp.text, short(act))
        if not exp.matches(act):
            return "%s: the doc shows %s (±%.3g), the daemon answered %r" % (path, exp.text, exp.tol, act)
        if exp.tol > 0 and abs(act - exp.value) > 0.8 * exp.tol:
            NEAR_EDGE.append("%s: %r is %.2f of the precision of the doc's %s from it: a tiny change would fail; show it with "
                             "another digit" % (path, act, abs(act - exp.value) / exp.tol, exp.text))
        return None
    if isinstance(exp, str):
        if not isinstance(act, str) or not match_string(exp, act):
            return "%s: the doc shows %s, the daemon answered %s" % (path, short(exp), short(act))
        return None
    if isinstance(exp, dict):
        if not isinstance(act, dict):
            return "%s: the doc shows an object, the daemon answered %s" % (path, short(act))
        for k, v in exp.items():
            if k == ELLIPSIS:  # "…": "…" says that the answer has more fields
                continue
            if k not in act:
                return "%s: the doc shows a field %s, the daemon's answer has none (it has %s)" % (path, json.dumps(k, ensure_ascii=False),
                                                                                                   ", ".join(sorted(act)) or "no fields")
            why = match_value(v, act[k], "%s.%s" % (path, k))
            if why:
                return why
        return None
    if isinstance(exp, list):
        if not isinstance(act, list):
            return "%s: the doc shows an array, the daemon answered %s" % (path, short(act))
        return match_sequence(exp, act, lambda e, a, i: match_value(e, a, "%s[%d]" % (path, i)), is_wild,
                              "%s: the doc shows %%d elements, the daemon answered %%d" % path)
    if exp is None or isinstance(exp, bool):
        if act is not exp:
            return "%s: the doc shows %s, the daemon answered %s" % (path, json.dumps(exp), short(act))
        return None
    return "%s: the doc shows %r, which the test does not know how to compare" % (path, exp)


def match_sequence(exp: list, act: list, match_one, wild, count_message: str) -> Optional[str]:
    """Pairs exp with act in order, a wild element of exp standing for any number of act's."""
    if not any(wild(e) for e in exp):
        if len(exp) != len(act):
            # Say where they part first, if they do before one of them ends.
            for i, (e, a) in enumerate(zip(exp, act)):
                why = match_one(e, a, i)
                if why:
                    return why
            return count_message % (len(exp), len(act))
        for i, (e, a) in enumerate(zip(exp, act)):
            why = match_one(e, a, i)
            if why:
                return why
        return None
    best: List[Tuple[int, str]] = [(-1, count_message % (len([e for e in exp if not wild(e)]), len(act)))]

    def go(i: int, j: int) -> bool:
        if i == len(exp):
            return j == len(act)
        if wild(exp[i]):
            return any(go(i + 1, k) for k in range(j, len(act) + 1))
        if j >= len(act):
            return False
        why = match_one(exp[i], act[j], j)
        if why:
            if i > best[0][0]:
                best[0] = (i, why)
            return False
        return go(i + 1, j + 1)

    return None if go(0, 0) else best[0][1]


def norm(s: str) -> str:
    return " ".join(s.split())


def match_item(exp: Item, act: Item, index: int) -> Optional[str]:
    where = "answer item %d%s" % (index + 1, exp.where)
    if exp.kind == "json":
        if act.kind != "json":
            return "%s: the doc shows JSON %s, the daemon printed %s" % (where, short(exp.text, 80), short(act.text, 80))
        return match_value(exp.value, act.value, "%s $" % where)
    if exp.kind == "head":
        if act.kind != "head":
            return "%s: the doc shows the status line %r, the daemon printed %s" % (where, exp.value[0], short(act.text, 80))
        if not match_string(norm(exp.value[0]), norm(act.value[0])):
            return "%s: the doc shows %r, the daemon answered %r" % (where, exp.value[0], act.value[0])
        for h in exp.value[1:]:
            name, _, value = h.partition(":")
            found = [a for a in act.value[1:] if a.partition(":")[0].strip().lower() == name.strip().lower()]
            if not any(match_string(norm(value), norm(a.partition(":")[2])) for a in found):
                return "%s: the doc shows the header %r, the daemon answered %s" % (where, h, found or "without it")
        return None
    if act.kind != "text" and act.kind != "json":
        return "%s: the doc shows the line %r, the daemon printed %s" % (where, exp.value, short(act.text, 80))
    if not match_string(norm(exp.text), norm(act.text)):
        return "%s: the doc shows the line %r, the daemon printed %r" % (where, norm(exp.text), norm(act.text)[:300])
    return None


def shown_statuses(items: List[Item]) -> set:
    """The HTTP error statuses a shown answer names."""
    found = set()

    def walk(v):
        if isinstance(v, dict):
            for k, x in v.items():
                if k == "status" and isinstance(x, Num) and x.value.is_integer():
                    found.add(int(x.value))
                walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)

    for it in items:
        if it.kind == "json":
            walk(it.value)
        else:
            found.update(int(s) for s in re.findall(r"\b([45]\d\d)\b", it.text))
    return found


# --- run7.mat: a file as a lab's script saves it, with the lab's own names ------------------------

def write_lab_mat(path: str, n: int = 500, ts: float = 2e-4):
    """A MATLAB v5 file (save -v6: uncompressed) with err_x, pos_x, dac_x (n×1 double) and dt_s:
    a 1 mm move in the first half of n samples, then rest; a few µm of error, and a feedback
    signal."""
    import math
    import struct

    def element(kind: int, payload: bytes) -> bytes:
        return struct.pack("<II", kind, len(payload)) + payload + b"\0" * (-len(payload) % 8)

    def matrix(name: str, values: List[float]) -> bytes:
        body = element(6, struct.pack("<II", 6, 0))  # miUINT32 array flags: mxDOUBLE_CLASS
        body += element(5, struct.pack("<ii", len(values), 1))  # miINT32 dimensions
        body += element(1, name.encode("ascii"))  # miINT8 name
        body += element(9, struct.pack("<%dd" % len(values), *values))  # miDOUBLE real part
        return element(14, body)  # miMATRIX

    k = range(n)
    s = [min(1.0, i / (0.5 * n)) for i in k]
    pos = [1e-3 * (x - math.sin(2 * math.pi * x) / (2 * math.pi)) for x in s]
    err = [2e-6 * math.sin(2 * math.pi * x) * (1 - x) + 1e-7 * math.sin(0.3 * i) for i, x in zip(k, s)]
    dac = [40.0 * math.sin(2 * math.pi * x) for x in s]
    header = b"MATLAB 5.0 MAT-file, written by tests/docs/api_curl_test.py".ljust(116, b" ") + b"\0" * 8 + struct.pack("<H", 0x0100) + b"IM"
    with open(path, "wb") as f:
        f.write(header + matrix("err_x", err) + matrix("pos_x", pos) + matrix("dac_x", dac) + matrix("dt_s", [ts]))


# --- the daemon and the shell ----------------------------------------------------------------------

class Daemon:
    def __init__(self, binary: str, root: str):
        self.dir = os.path.join(root, "daemon")
        os.mkdir(self.dir)
        self.storage = "sqlite:" + os.path.join(self.dir, "db")
        port_file = os.path.join(self.dir, "port")
        self.log_path = os.path.join(self.dir, "log")
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen([binary, "serve", "--listen", "127.0.0.1", "--port", "0", "--port-file", port_file,
                                      "--storage", self.storage], stdout=self.log, stderr=subprocess.STDOUT)
        for _ in range(400):
            if os.path.exists(port_file) and open(port_file).read().strip():
                break
            if self.proc.poll() is not None:
                raise SystemExit("fftuned exited at start:\n" + open(self.log_path).read())
            time.sleep(0.05)
        else:
            raise SystemExit("fftuned wrote no port file in 20 s")
        self.base = "http://127.0.0.1:%s" % open(port_file).read().strip()

    def close(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.log.close()


SETUP = r"""
set -E -o pipefail
# A failing command is reported with its line; not a reader of a pipe that stopped reading
# (curl … | head -3: curl's write error 23, SIGPIPE's 141), which no reader would notice.
trap 'doctest_status=$?; case $doctest_status in 23|141) ;; *) echo "doctest-error ${BASH_SOURCE[0]:-?}:$LINENO: exit status $doctest_status: $BASH_COMMAND" >&2 ;; esac' ERR
# every answer's head goes to a file of its own, its command line next to it (the doc's commands
# are not changed: a -D of their own comes later and wins)
curl() {
  local h; h=$(mktemp "$DOCTEST_HEADERS/h.XXXXXX")
  printf 'curl %s\n' "$*" > "$h.cmd"
  command curl -q -D "$h" "$@"  # -q: no ~/.curlrc
}
"""


class Shell:
    def __init__(self, root: str, env: dict):
        self.root = root
        self.headers = os.path.join(root, "headers")
        os.mkdir(self.headers)
        self.work = os.path.join(root, "work")
        os.mkdir(self.work)
        env = dict(env, DOCTEST_HEADERS=self.headers)
        # A session of its own, so that whatever a block leaves running ends with it (close()).
        self.proc = subprocess.Popen(["bash", "--noprofile", "--norc"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, cwd=self.work, env=env, start_new_session=True)
        self.buffer = b""
        self.send(SETUP)
        self.count = 0

    def send(self, text: str):
        self.proc.stdin.write(text.encode("utf-8"))
        self.proc.stdin.flush()

    def run(self, text: str) -> Tuple[Optional[int], str, str, List[Tuple[int, str]], float]:
        """Runs a block; (bash's status or None if bash ended or timed out, stdout, stderr, the HTTP
        statuses with their curl command lines, seconds)."""
        self.count += 1
        base = os.path.join(self.root, "block-%02d" % self.count)
        with open(base + ".sh", "w", encoding="utf-8") as f:
            f.write(text)
        marker = "__doctest_done_%d__" % self.count
        t0 = time.monotonic()
        self.send("source %s.sh </dev/null >%s.out 2>%s.err; echo %s $?\n" % (base, base, base, marker))
        status = None
        deadline = t0 + BLOCK_TIMEOUT_S
        while True:
            m = re.search((r"%s (\d+)\n" % marker).encode(), self.buffer)
            if m:
                status = int(m.group(1))
                self.buffer = self.buffer[m.end():]
                break
            left = deadline - time.monotonic()
            if left <= 0:
                break
            ready, _, _ = select.select([self.proc.stdout], [], [], left)
            if not ready:
                continue
            chunk = os.read(self.proc.stdout.fileno(), 65536)
            if not chunk:
                break
            self.buffer += chunk
        seconds = time.monotonic() - t0
        out = open(base + ".out", encoding="utf-8", errors="replace").read() if os.path.exists(base + ".out") else ""
        err = open(base + ".err", encoding="utf-8", errors="replace").read() if os.path.exists(base + ".err") else ""
        if self.buffer:  # bash's own output (there should be none)
            err += self.buffer.decode("utf-8", "replace")
            self.buffer = b""
        statuses = []
        for name in sorted(os.listdir(self.headers)):
            p = os.path.join(self.headers, name)
            if name.endswith(".cmd"):
                continue
            command = open(p + ".cmd", encoding="utf-8", errors="replace").read().strip() if os.path.exists(p + ".cmd") else "curl"
            for line in open(p, encoding="latin-1"):
                m = re.match(r"HTTP/[0-9.]+ (\d{3})", line)
                if m and not m.group(1).startswith("1"):
                    statuses.append((int(m.group(1)), command))
        for name in os.listdir(self.headers):
            os.remove(os.path.join(self.headers, name))
        return status, out, err, statuses, seconds

    def close(self):
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        try:
            os.killpg(self.proc.pid, signal.SIGTERM)  # the group bash leads, and only it
        except ProcessLookupError:
            pass
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


# --- the test ----------------------------------------------------------------------------------------

def indent(text: str, limit: int = 6000, first_line: Optional[int] = None) -> str:
    """text indented, its lines numbered from first_line (their lines in the doc) if given."""
    text = text.rstrip("\n")
    if len(text) > limit:
        text = text[:limit] + "\n…(%d characters in all)" % len(text)
    if not text:
        return "    (nothing)"
    if first_line is None:
        return "\n".join("    " + s for s in text.split("\n"))
    return "\n".join("%5d  %s" % (first_line + i, s) for i, s in enumerate(text.split("\n")))


def check_block(doc: str, block: Block, status, out: str, err: str, statuses: List[int]) -> List[str]:
    """The reasons the block fails (none: it runs and answers as the doc shows)."""
    problems = []
    if status is None:
        problems.append("the block did not finish within %.0f s (or bash ended)" % BLOCK_TIMEOUT_S)
    errors = [s for s in err.split("\n") if s.startswith("doctest-error ")]
    seen = set()
    for e in errors:
        m = re.match(r"doctest-error (.*?):(\d+): (.*)", e)
        if m and m.group(1).endswith(".sh") and "block-" in m.group(1):
            key = (int(m.group(2)), m.group(3))
            if key in seen:
                continue
            seen.add(key)
            problems.append("%s:%d: a command failed (%s)" % (doc, block.line + int(m.group(2)), m.group(3)))
    if errors and not seen:
        problems.append("a command failed: " + errors[0][len("doctest-error "):])
    shown = items_of(block.answer.text, doc=True) if block.answer else []
    for it in shown:
        it.where = " (%s:%d)" % (doc, block.answer.line + 1 + it.line)
    errors_shown = shown_statuses(shown)
    for s, command in statuses:
        if s >= 400 and s not in errors_shown:
            problems.append("HTTP %d, which the doc's answer does not show, for %s" % (s, command.replace(DOCTEST_BASE[0], DOC_BASE) if DOCTEST_BASE else command))
    actual = items_of(out, doc=False)
    del NEAR_EDGE[:]
    if block.answer is None:
        if actual:
            problems.append("the block prints an answer, and the doc shows none after it (a ```json or ```text block)")
    else:
        why = match_sequence(shown, actual, match_item, lambda it: it.kind == "text" and it.text.strip() == ELLIPSIS,
                             "the doc shows %d answer items, the daemon printed %d")
        if why:
            problems.append("the answer differs from the doc's (%s:%d): %s" % (doc, block.answer.line, why))
    return problems


def main(argv: List[str]) -> int:
    args = [a for a in argv[1:] if not a.startswith("-")]
    verbose = "-v" in argv
    keep = "--keep" in argv
    here = os.path.dirname(os.path.abspath(__file__))
    doc_path = args[0] if args else os.path.join(here, "..", "..", "docs", "api.md")
    repo = os.path.abspath(os.path.join(here, "..", ".."))
    doc = os.path.abspath(doc_path)
    doc = os.path.relpath(doc, repo) if doc.startswith(repo + os.sep) else os.path.relpath(doc)  # docs/api.md
    binary = os.environ.get("FFTUNED")
    if not binary or not os.access(binary, os.X_OK):
        print("skipped: FFTUNED is not set to the fftuned binary (ctest sets it)")
        return SKIP
    for tool in ("bash", "curl", "jq"):
        if not shutil.which(tool):
            print("skipped: %s is not installed (the doc's blocks use it; ./fftune.sh test installs it)" % tool)
            return SKIP
    blocks = parse_doc(doc_path)
    shell_blocks = [b for b in blocks if b.shell]
    if not any(DOC_BASE + "/api/v1" in b.text for b in shell_blocks if b.runs):
        print("%s: no block sets api=%s/api/v1, the base URL this test replaces by its daemon's" % (doc, DOC_BASE))
        return 1

    root = tempfile.mkdtemp(prefix="fftune-doctest-")
    bindir = os.path.join(root, "bin")
    os.mkdir(bindir)
    os.symlink(os.path.abspath(binary), os.path.join(bindir, "fftuned"))
    t0 = time.monotonic()
    daemon = Daemon(binary, root)
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""), FFTUNE_STORAGE=daemon.storage, LC_ALL="C.UTF-8")
    shell = Shell(root, env)
    write_lab_mat(os.path.join(shell.work, "run7.mat"))
    failures = 0
    ran = checked = 0
    skipped = []
    try:
        for b in shell_blocks:
            if not b.runs:
                skipped.append(b)
                print("skipped: %s:%d (```%s norun)%s" % (doc, b.line, b.lang, ", and its answer at line %d" % b.answer.line if b.answer else ""))
                continue
            DOCTEST_BASE[:] = [daemon.base]
            status, out, err, statuses, seconds = shell.run(b.text.replace(DOC_BASE, daemon.base))
            ran += 1
            checked += 1 if b.answer else 0
            problems = check_block(doc, b, status, out, err, statuses)
            if verbose or problems:
                print("%s %s:%d (%.2f s, HTTP %s)" % ("FAIL" if problems else "ok  ", doc, b.line, seconds,
                                                       ",".join(str(s) for s in sorted(x for x, _ in statuses)) or "-"))
            for note in [] if problems else NEAR_EDGE:
                print("note: %s:%d: %s" % (doc, b.answer.line, note))
            if problems:
                failures += 1
                for p in problems:
                    print("  " + p)
                print("  --- the block (%s:%d)" % (doc, b.line))
                print(indent(b.text, first_line=b.line + 1))
                if b.answer:
                    print("  --- the answer the doc shows (%s:%d)" % (doc, b.answer.line))
                    print(indent(b.answer.text, first_line=b.answer.line + 1))
                print("  --- what it printed")
                print(indent(out))
                if err.strip():
                    print("  --- its stderr")
                    print(indent(err))
            elif verbose:
                print(indent(out, 3000))
            if status is None:
                print("  bash did not come back: the blocks after this one are not run")
                failures += 1
                break
    finally:
        shell.close()
        daemon.close()
        if failures:
            print("--- the daemon's log (the end)")
            print(indent(open(daemon.log_path, errors="replace").read()[-4000:]))
        if keep:
            print("kept: " + root)
        else:
            shutil.rmtree(root, ignore_errors=True)
    print("%s: %d shell blocks, %d run (%d with an answer checked), %d skipped as norun (%s); %d failed; %.1f s" % (
        doc, len(shell_blocks), ran, checked, len(skipped), ", ".join("line %d" % b.line for b in skipped) or "none", failures,
        time.monotonic() - t0))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
