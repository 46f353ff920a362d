#!/usr/bin/env python3
"""Every GIF in docs/figures plays exactly the duration it claims.

docs/figures/gif_durations.txt (written by make_figures.sh) lists each GIF with
the --duration it was made with; this reads the GIF's frame delays (Graphic
Control Extensions, in centiseconds) block by block and checks that one loop
adds up to round(100 * duration) cs, and that no GIF is missing from the list.

usage: check_gif_durations.py SOURCE_DIR"""
import pathlib
import sys


def frame_delays(data):
    """The frame delays (cs) of a GIF, walking its blocks as GIF89a lays them out."""
    if data[:3] != b"GIF" or len(data) < 13:
        raise ValueError("not a GIF")
    i = 13
    if data[10] & 0x80:
        i += 3 << ((data[10] & 7) + 1)
    delays = []

    def skip_sub_blocks(i):
        while data[i] != 0:
            i += data[i] + 1
        return i + 1

    while i < len(data):
        block = data[i]
        i += 1
        if block == 0x3B:
            return delays
        if block == 0x21:
            label = data[i]
            i += 1
            if label == 0xF9 and data[i] == 4:
                delays.append(data[i + 2] | (data[i + 3] << 8))
            i = skip_sub_blocks(i)
        elif block == 0x2C:
            packed = data[i + 8]
            i += 9
            if packed & 0x80:
                i += 3 << ((packed & 7) + 1)
            i = skip_sub_blocks(i + 1)
        else:
            raise ValueError(f"unknown block 0x{block:02x} at byte {i - 1}")
    raise ValueError("no trailer")


def main(root):
    figures = pathlib.Path(root) / "docs" / "figures"
    claimed = {}
    for n, line in enumerate((figures / "gif_durations.txt").read_text().splitlines(), 1):
        if line.strip():
            name, seconds = line.split()
            claimed[name] = float(seconds)
    failures = []
    gifs = sorted(figures.glob("*.gif"))
    for gif in gifs:
        if gif.name not in claimed:
            failures.append(f"{gif.name}: not in gif_durations.txt (made outside make_figures.sh?)")
            continue
        delays = frame_delays(gif.read_bytes())
        total = sum(delays)
        expected = round(100 * claimed[gif.name])
        status = "ok" if total == expected else "WRONG"
        print(f"{gif.name}: {len(delays)} frames, {total / 100:.2f} s (claimed {claimed[gif.name]:g} s) {status}")
        if total != expected:
            failures.append(f"{gif.name}: plays {total / 100:.2f} s, claims {claimed[gif.name]:g} s")
    for name in sorted(set(claimed) - {g.name for g in gifs}):
        failures.append(f"{name}: listed in gif_durations.txt but missing")
    for f in failures:
        print(f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
