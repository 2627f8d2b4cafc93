#!/usr/bin/python3
"""Checks that the card tables of material/README.md, between its "card keys" markers, are what
the law registry prints (suffusion-point --print-card-keys markdown): docs and code cannot drift.

    check_card_tables.py SUFFUSION_POINT README
"""
import subprocess
import sys

BEGIN, END = "<!-- card keys: begin (generated) -->\n", "<!-- card keys: end -->"


def main():
    tool, readme = sys.argv[1:3]
    generated = subprocess.run([tool, "--print-card-keys", "markdown"], capture_output=True, text=True,
                               check=True).stdout.rstrip("\n")
    text = open(readme).read()
    if BEGIN not in text or END not in text:
        sys.exit(readme + ": no card-keys markers")
    documented = text[text.index(BEGIN) + len(BEGIN):text.index(END)].rstrip("\n")
    if documented != generated:
        sys.exit(readme + ": the card tables differ from the registry; paste the output of\n  " + tool +
                 " --print-card-keys markdown\nbetween the markers.")
    print("card tables current: 1 passed, 0 failed")


if __name__ == "__main__":
    main()
