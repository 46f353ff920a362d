#!/usr/bin/env python3
"""The plugin ABI fingerprint: the headers may change only with SKINNING_PLUGIN_API_VERSION.

The ABI headers are every header a plugin's entry point reaches: the closure of
`#include "skinning/..."` from core/include/skinning/plugin/registry.h. Each is
fingerprinted (SHA-256) after normalization, so that what cannot change the
compiled interface does not count:
  - comments, line continuations and all whitespace between tokens (a reindent,
    a rewrapped line, `> >` against `>>`);
  - the order of #include lines (they are hashed as a sorted set);
  - adjacent string literals, which are joined ("ab" "c" is "abc").
Preprocessor directives keep their line ends; everything else is compared token
by token (string, character and raw string literals verbatim).

core/abi/plugin_api.txt records, per API version, the header list and hashes.

  tools/abi_fingerprint.py            check (ctest abi.plugin_api); exit status 1 with
                                      the header that changed and what to do
  tools/abi_fingerprint.py --update   record the current version's fingerprint (refused
                                      when that version is recorded with other headers)
  tools/abi_fingerprint.py --self-test   check the normalization on scratch copies
                                      (ctest abi.fingerprint_self_test)
"""
import argparse
import hashlib
import os
import re
import shutil
import sys
import tempfile

INCLUDE_ROOT = os.path.join("core", "include")
ENTRY_HEADER = "skinning/plugin/registry.h"
RECORD = os.path.join("core", "abi", "plugin_api.txt")
UPDATE_COMMAND = "python3 tools/abi_fingerprint.py --update"
VERSION_RE = re.compile(r"^\s*#\s*define\s+SKINNING_PLUGIN_API_VERSION\s+(\d+)\s*$", re.M)

# One C++ preprocessing token, a comment, or whitespace (alternatives in this order).
TOKEN_RE = re.compile(
    r"""(?P<comment>//[^\n]*|/\*.*?\*/)
      | (?P<raw>(?:u8|u|U|L)?R"(?P<delim>[^()\\\s]{0,16})\(.*?\)(?P=delim)")
      | (?P<string>(?:u8|u|U|L)?"(?:[^"\\\n]|\\.)*")
      | (?P<char>(?:u8|u|U|L)?'(?:[^'\\\n]|\\.)*')
      | (?P<word>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<number>\.?[0-9](?:[eEpP][+-]|'[0-9A-Za-z_]|[0-9A-Za-z_.])*)
      | (?P<newline>\n)
      | (?P<space>[ \t\r\f\v]+)
      | (?P<other>.)""",
    re.S | re.X)


def tokens(text):
    """The file's preprocessing tokens, with "\\n" for the end of each directive line."""
    text = re.sub(r"\\\r?\n", "", text)  # line continuations (translation phase 2)
    out, line_start, in_directive = [], True, False
    for m in TOKEN_RE.finditer(text):
        kind = m.lastgroup if m.lastgroup != "delim" else "raw"
        if kind in ("comment", "space"):
            continue
        if kind == "newline":
            if in_directive:
                out.append("\n")
            line_start, in_directive = True, False
            continue
        token = m.group(0)
        if line_start and token == "#":
            in_directive = True
        line_start = False
        if kind == "string" and out and out[-1].startswith('"') and token.startswith('"'):
            out[-1] = out[-1][:-1] + token[1:]  # adjacent literals are one literal
        else:
            out.append(token)
    if in_directive:
        out.append("\n")
    return out


def split_directives(toks):
    """(sorted #include lines, every other token) of a token list."""
    includes, rest, i = [], [], 0
    while i < len(toks):
        if toks[i] == "#" and (i == 0 or toks[i - 1] == "\n") and i + 1 < len(toks) and toks[i + 1] == "include":
            end = toks.index("\n", i)
            includes.append(" ".join(toks[i:end]))
            i = end + 1
        else:
            rest.append(toks[i])
            i += 1
    return sorted(includes), rest


def fingerprint(text):
    includes, rest = split_directives(tokens(text))
    normalized = "\n".join(includes) + "\n--\n" + " ".join(rest)
    return hashlib.sha256(normalized.encode("utf-8")).hexdigest()


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def abi_headers(include_root):
    """{header: fingerprint} for the #include "skinning/..." closure of the entry header."""
    result, pending = {}, [ENTRY_HEADER]
    while pending:
        header = pending.pop()
        if header in result:
            continue
        path = os.path.join(include_root, header)
        if not os.path.isfile(path):
            raise SystemExit(f"abi: {header} is included but {path} does not exist")
        text = read(path)
        result[header] = fingerprint(text)
        includes, _ = split_directives(tokens(text))
        for line in includes:
            m = re.fullmatch(r'# include "(skinning/[^"]+)"', line)
            if m:
                pending.append(m.group(1))
    return dict(sorted(result.items()))


def api_version(include_root):
    m = VERSION_RE.search(read(os.path.join(include_root, ENTRY_HEADER)))
    if not m:
        raise SystemExit(f"abi: no #define SKINNING_PLUGIN_API_VERSION in {ENTRY_HEADER}")
    return int(m.group(1))


HEADER = """\
# The plugin ABI fingerprint, one block per SKINNING_PLUGIN_API_VERSION: the headers
# a plugin's entry point reaches (the #include "skinning/..." closure of
# skinning/plugin/registry.h) and a SHA-256 of each, blind to comments, whitespace,
# include order and split string literals (see tools/abi_fingerprint.py).
# Checked by ctest abi.plugin_api. Written, never by hand, with
#   {command}
# after bumping SKINNING_PLUGIN_API_VERSION in registry.h.
""".format(command=UPDATE_COMMAND)


def read_record(path):
    """{version: {header: fingerprint}}; empty when the file does not exist."""
    record, current = {}, None
    if not os.path.exists(path):
        return record
    for number, line in enumerate(read(path).splitlines(), 1):
        if not line.strip() or line.startswith("#"):
            continue
        fields = line.split()
        if fields[0] == "version" and len(fields) == 2 and fields[1].isdigit():
            current = record.setdefault(int(fields[1]), {})
        elif current is not None and len(fields) == 2 and re.fullmatch(r"[0-9a-f]{64}", fields[1]):
            current[fields[0]] = fields[1]
        else:
            raise SystemExit(f"{path}:{number}: not a line of the ABI record: {line!r}")
    return record


def write_record(path, record):
    lines = [HEADER]
    for version in sorted(record):
        lines.append(f"version {version}")
        lines += [f"  {header} {digest}" for header, digest in record[version].items()]
        lines.append("")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    os.replace(path + ".tmp", path)


def differences(recorded, current):
    """Messages naming each header added, removed or changed."""
    found = []
    for header in sorted(set(recorded) | set(current)):
        if header not in current:
            found.append(f"ABI header {header} is no longer reached from {ENTRY_HEADER}")
        elif header not in recorded:
            found.append(f"ABI header {header} is new (now reached from {ENTRY_HEADER})")
        elif recorded[header] != current[header]:
            found.append(f"ABI header {header} changed")
    return found


def check(root, record_path):
    """The problems, empty when the headers are what the record says for their version."""
    include_root = os.path.join(root, INCLUDE_ROOT)
    version, current = api_version(include_root), abi_headers(include_root)
    record = read_record(record_path)
    if version not in record:
        known = ", ".join(map(str, sorted(record))) or "none"
        return [f"SKINNING_PLUGIN_API_VERSION is {version} but {record_path} records no fingerprint for it "
                f"(recorded: {known}): run {UPDATE_COMMAND} to record the new fingerprint"]
    return [f"{message}: bump SKINNING_PLUGIN_API_VERSION in registry.h (now {version}) and run "
            f"{UPDATE_COMMAND} to record the new fingerprint" for message in differences(record[version], current)]


def update(root, record_path):
    include_root = os.path.join(root, INCLUDE_ROOT)
    version, current = api_version(include_root), abi_headers(include_root)
    record = read_record(record_path)
    if version in record and record[version] != current:
        found = "; ".join(differences(record[version], current))
        raise SystemExit(f"abi: version {version} is already recorded with other headers ({found}): "
                         f"bump SKINNING_PLUGIN_API_VERSION in registry.h first")
    if record.get(version) == current:
        return f"abi: version {version} is recorded already, {len(current)} headers unchanged"
    record[version] = current
    write_record(record_path, record)
    return f"abi: recorded version {version}: " + ", ".join(current)


def self_test(root):
    """Runs the check on scratch copies of core/include; returns the failures."""
    failures = []
    with tempfile.TemporaryDirectory() as scratch:
        def fresh():
            tree = os.path.join(scratch, "tree")
            shutil.rmtree(tree, ignore_errors=True)
            shutil.copytree(os.path.join(root, INCLUDE_ROOT), os.path.join(tree, INCLUDE_ROOT))
            record = os.path.join(tree, RECORD)
            write_record(record, {api_version(os.path.join(tree, INCLUDE_ROOT)): abi_headers(os.path.join(tree, INCLUDE_ROOT))})
            return tree, record

        def edit(tree, header, change):
            path = os.path.join(tree, INCLUDE_ROOT, header)
            text = read(path)
            changed = change(text)
            if changed == text:
                failures.append(f"self-test: the edit of {header} changed nothing (the test is stale)")
            with open(path, "w", encoding="utf-8") as f:
                f.write(changed)

        def expect(what, tree, record, *needles):
            problems = check(tree, record)
            if not needles and problems:
                failures.append(f"{what}: expected no problem, got {problems}")
            for needle in needles:
                if not any(needle in p for p in problems):
                    failures.append(f"{what}: expected a problem containing {needle!r}, got {problems}")

        tree, record = fresh()
        expect("unchanged copy", tree, record)

        # Comments, whitespace, include order, split literals and continuations: not the ABI.
        def reformat(text):  # lines with literals kept as they are: spaces inside them count
            lines = [line if '"' in line or "'" in line else
                     "  " + line.replace(" ", "   ").replace("{", "\n  {  // brace\n") for line in text.split("\n")]
            return "// a new comment\n/* and\n a block */\n" + "\n\n".join(lines)
        edit(tree, "skinning/mesh.h", reformat)
        edit(tree, "skinning/plugin/interfaces.h", lambda t: re.sub(
            r'(#include "skinning/animation.h"\n)(#include "skinning/character.h"\n)', r"\2\1", t))
        edit(tree, "skinning/plugin/registry.h", lambda t: t.replace('"no "', '"n" "o "', 1))
        expect("comments, whitespace, include order, split literal", tree, record)

        # A changed token in any reached header, also one reached indirectly.
        for header in ("skinning/plugin/registry.h", "skinning/rotation.h", "skinning/plugin/parameters.h"):
            tree, record = fresh()
            edit(tree, header, lambda t: t.replace("namespace skinning {", "namespace skinning {\nstruct AbiProbe {};", 1))
            expect(f"a struct added to {header}", tree, record, f"ABI header {header} changed",
                   "bump SKINNING_PLUGIN_API_VERSION", UPDATE_COMMAND)
        tree, record = fresh()
        edit(tree, "skinning/mesh.h", lambda t: re.sub(r"\bint\b", "long", t, count=1))
        expect("int made long in mesh.h", tree, record, "ABI header skinning/mesh.h changed")
        tree, record = fresh()
        edit(tree, "skinning/error.h", lambda t: t.replace('#pragma once', '#pragma once\n#define SKINNING_PROBE 1', 1))
        expect("a macro added to error.h", tree, record, "ABI header skinning/error.h changed")

        # A header newly reached is part of the ABI; a header not reached is not.
        tree, record = fresh()
        edit(tree, "skinning/skeleton.h", lambda t: t.replace('#pragma once', '#pragma once\n#include "skinning/metrics.h"', 1))
        expect("metrics.h newly included", tree, record, "ABI header skinning/metrics.h is new")
        tree, record = fresh()
        edit(tree, "skinning/session.h", lambda t: t + "\nstruct NotAbi {};\n")
        expect("session.h (not reached) changed", tree, record)

        # A bumped version needs its fingerprint recorded; --update records it, and
        # refuses to record other headers under a version recorded already.
        tree, record = fresh()
        edit(tree, "skinning/mesh.h", lambda t: t + "\nstruct AbiProbe {};\n")
        try:
            update(tree, record)
            failures.append("--update recorded changed headers under an old version")
        except SystemExit as refusal:
            if "bump SKINNING_PLUGIN_API_VERSION" not in str(refusal):
                failures.append(f"--update refused with an unclear message: {refusal}")
        edit(tree, "skinning/plugin/registry.h", lambda t: VERSION_RE.sub(
            lambda m: m.group(0).replace(m.group(1), str(int(m.group(1)) + 1)), t))
        expect("version bumped, not recorded", tree, record, "records no fingerprint for it", UPDATE_COMMAND)
        update(tree, record)
        expect("version bumped and recorded", tree, record)
        if len(read_record(record)) != 2:
            failures.append("--update did not keep the older version's block")
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--root", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        help="the source tree (default: this script's parent folder)")
    parser.add_argument("--update", action="store_true", help="record the current version's fingerprint")
    parser.add_argument("--self-test", action="store_true", help="test the fingerprint on scratch copies")
    args = parser.parse_args()
    record = os.path.join(args.root, RECORD)
    if args.update:
        print(update(args.root, record))
        return 0
    if args.self_test:
        failures = self_test(args.root)
        for f in failures:
            print(f, file=sys.stderr)
        print("abi self-test: " + ("FAILED" if failures else "passed"))
        return 1 if failures else 0
    problems = check(args.root, record)
    for p in problems:
        print(p, file=sys.stderr)
    if not problems:
        print(f"abi: version {api_version(os.path.join(args.root, INCLUDE_ROOT))}, "
              f"{len(abi_headers(os.path.join(args.root, INCLUDE_ROOT)))} headers as recorded")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
