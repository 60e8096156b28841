#!/usr/bin/python3
"""Hash every file under OUT_DIR for tools/regress/hash_outputs.sh (docs/regression.md).

Usage: hash_tree.py OUT_DIR WORK_DIR REPO_DIR > hashes.txt

One line per file, sorted by path: "<sha256>  <path relative to OUT_DIR>". JSON (.json, and
.jsonl line by line) is hashed after normalising: the keys in DROP_KEYS removed at any depth
(timing and machine-dependent values), the absolute WORK_DIR and REPO_DIR replaced by <work>
and <repo> in strings, then dumped with sorted keys. Text files (.csv, .txt) get the same path
replacement. An MP4 is hashed by its stream layout from ffprobe (codec, size, pixel format,
frame rate, frame count): x264's bytes and decoded pixels depend on its thread count, which it
takes from the number of cores; the PNG frames fed to the encoder are hashed byte for byte
instead (tof video --png-dir). Every other file is hashed byte for byte. Standard library only.
"""
import hashlib
import json
import os
import subprocess
import sys

# Values that depend on the clock or the machine, never on the physics (docs/regression.md).
DROP_KEYS = {
    "seconds",            # render meta.json stats.seconds, solve.json: wall-clock time
    "seconds_per_pixel",  # solve.json
    "commit",             # git commit of the binary (meta.json, solve.json, phi.json)
}

FFPROBE = ["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
           "stream=codec_name,width,height,pix_fmt,r_frame_rate,nb_read_frames", "-of", "csv=p=0"]


def normalise(value, subs):
    if isinstance(value, dict):
        return {k: normalise(v, subs) for k, v in value.items() if k not in DROP_KEYS}
    if isinstance(value, list):
        return [normalise(v, subs) for v in value]
    if isinstance(value, str):
        for old, new in subs:
            value = value.replace(old, new)
        return value
    return value


def dump(value):
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True).encode()


def digest(path, subs):
    ext = os.path.splitext(path)[1].lower()
    with open(path, "rb") as f:
        data = f.read()
    if ext == ".json":
        data = dump(normalise(json.loads(data), subs))
    elif ext == ".jsonl":
        data = b"\n".join(dump(normalise(json.loads(line), subs)) for line in data.splitlines() if line.strip())
    elif ext == ".mp4":
        try:
            data = subprocess.run(FFPROBE + [path], check=True, capture_output=True).stdout
        except (OSError, subprocess.CalledProcessError) as e:
            raise ValueError("ffprobe failed: %s" % e)
    elif ext in (".csv", ".txt"):
        text = data.decode()
        for old, new in subs:
            text = text.replace(old, new)
        data = text.encode()
    return hashlib.sha256(data).hexdigest()


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: hash_tree.py OUT_DIR WORK_DIR REPO_DIR")
    root, work, repo = (os.path.realpath(p) for p in sys.argv[1:])
    # Longest first: the work folder may lie inside the repository.
    subs = sorted([(work, "<work>"), (repo, "<repo>")], key=lambda s: -len(s[0]))
    lines = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames.sort()
        for name in filenames:
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, root)
            try:
                lines.append((rel, "%s  %s" % (digest(path, subs), rel)))
            except (ValueError, UnicodeDecodeError) as e:
                sys.exit("hash_tree.py: %s: cannot normalise (%s)" % (path, e))
    if not lines:
        sys.exit("hash_tree.py: no files under %s" % root)
    for _, line in sorted(lines):
        print(line)


if __name__ == "__main__":
    main()
