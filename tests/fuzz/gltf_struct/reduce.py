#!/usr/bin/env python3
"""Reduces a fuzz_gltf_struct finding to the JSON it needs, for a readable regression input:
drops members and array elements (whole subtrees first) while the fuzzer still reports
PATTERN on it. libFuzzer's -minimize_crash cuts bytes, which a JSON rarely survives.

  tests/fuzz/gltf_struct/reduce.py FUZZER INPUT PATTERN OUTPUT

PATTERN is a regular expression over the fuzzer's output (e.g. 'heap-buffer-overflow',
'outside the model', 'malloc\\('); the environment is tests/sanitizers/env.sh's. Only the JSON
is reduced (a .glb's BIN chunk is kept as it is)."""
import json, os, re, struct, subprocess, sys, tempfile


def split(data):
    if data[:4] == b"glTF":
        n = struct.unpack_from("<I", data, 12)[0]
        return json.loads(data[20:20 + n]), data[20 + n:]
    return json.loads(data), None


def join(doc, tail):
    text = json.dumps(doc, separators=(",", ":")).encode()
    if tail is None:
        return text
    text += b" " * (-len(text) % 4)
    return struct.pack("<III", 0x46546C67, 2, 20 + len(text) + len(tail)) + struct.pack("<II", len(text), 0x4E4F534A) + text + tail


class Oracle:
    def __init__(self, fuzzer, pattern):
        self.fuzzer, self.pattern, self.runs = fuzzer, re.compile(pattern), 0
        self.folder = tempfile.mkdtemp(prefix="vkdemo-reduce-")

    def __call__(self, data):
        self.runs += 1
        path = os.path.join(self.folder, "input")
        with open(path, "wb") as f:
            f.write(data)
        run = subprocess.run([self.fuzzer, "-malloc_limit_mb=2048", "-timeout=10", "-artifact_prefix=" + self.folder + "/", path],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        return run.returncode != 0 and bool(self.pattern.search(run.stdout.decode(errors="replace")))


def children(value):
    """(container, key) of every member and element, outermost first."""
    out = []
    pending = [value]
    while pending:
        v = pending.pop(0)
        keys = list(v.keys()) if isinstance(v, dict) else list(range(len(v) - 1, -1, -1)) if isinstance(v, list) else []
        for k in keys:
            out.append((v, k))
            pending.append(v[k])
    return out


def reduce(doc, tail, still_fails):
    changed = True
    while changed:
        changed = False
        dropped = []  # the subtrees deleted in this pass: nothing inside them is worth a run
        for container, key in children(doc):
            if any(container is v for v in dropped) or isinstance(container, list) and key >= len(container):
                continue
            saved = container[key]
            if isinstance(container, dict):
                del container[key]
            else:
                container.pop(key)
            if still_fails(join(doc, tail)):
                changed = True
                dropped += [saved] + [c[k] for c, k in children(saved)]
            elif isinstance(container, dict):
                container[key] = saved
            else:
                container.insert(key, saved)
    return doc


def main():
    fuzzer, source, pattern, output = sys.argv[1:5]
    with open(source, "rb") as f:
        data = f.read()
    oracle = Oracle(fuzzer, pattern)
    if not oracle(data):
        sys.exit(f"reduce.py: {source} does not give {pattern!r}")
    doc, tail = split(data)
    doc = reduce(doc, tail, oracle)
    with open(output, "wb") as f:
        f.write(join(doc, tail))
    print(f"reduce.py: {len(data)} -> {os.path.getsize(output)} bytes in {oracle.runs} runs")


if __name__ == "__main__":
    main()
