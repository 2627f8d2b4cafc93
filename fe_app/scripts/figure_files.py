"""What the plotting scripts of suffusion-fe share: a PNG written whole or not at all, and the
command line SCRIPT INPUT.csv OUT.png."""
import os
import sys


def save(figure, png_path):
    """Writes the figure under a temporary name and renames it, so that no partial PNG is left."""
    temporary = png_path + ".partial.png"
    figure.savefig(temporary, dpi=150, bbox_inches="tight")
    os.replace(temporary, png_path)


def run(draw, usage):
    """Calls draw(INPUT.csv, OUT.png) with the command-line arguments, or exits with the usage."""
    if len(sys.argv) != 3:
        sys.exit(usage)
    draw(sys.argv[1], sys.argv[2])
