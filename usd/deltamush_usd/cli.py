"""The command line: ``python -m deltamush_usd bake|stitch``.

Exit status 0 on success, 1 on an :class:`AdapterError` (bad input, missing library; the
message is printed and no output is left behind), 2 on bad arguments (argparse).
"""

import argparse
import math
import os
import sys
import time

from deltamush_usd import __version__
from deltamush_usd.bake import BakeOptions, bake, parse_frames
from deltamush_usd.errors import AdapterError
from deltamush_usd.stitch import stitch


def _parser():
    """The argparse parser of both subcommands."""
    parser = argparse.ArgumentParser(
        prog="python -m deltamush_usd",
        description="Bake deltamush point caches (Delta Mush without self-intersections) "
        "for UsdSkel characters.",
    )
    parser.add_argument("--version", action="version", version=f"deltamush_usd {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    b = commands.add_parser(
        "bake",
        help="bake INPUT into OUTPUT (a stage sublayering a new cache layer over INPUT)",
        description="Bake every skinned mesh under every SkelRoot of INPUT. OUTPUT is the "
        "stage to open: it sublayers OUTPUT_STEM.cache.EXT (points and extent per time "
        "code, skinning blocked) over INPUT, which is never modified.",
    )
    b.add_argument("input", metavar="INPUT", help="a .usd/.usda/.usdc file with UsdSkel characters")
    b.add_argument("-o", "--output", required=True, metavar="OUTPUT", help=".usda, .usdc or .usd")
    b.add_argument(
        "--frames",
        metavar="A:B",
        help="time codes A to B, both included (default: the stage's range)",
    )
    b.add_argument(
        "--iterations",
        type=int,
        metavar="N",
        help="smoothing iterations (default: the library's, 10)",
    )
    b.add_argument("--no-mush", action="store_true", help="plain skinning: 0 smoothing iterations")
    b.add_argument("--no-collisions", action="store_true", help="do not resolve self-intersections")
    b.add_argument(
        "--min-separation",
        type=float,
        metavar="FRAC",
        help="gap kept between colliding elements, as a fraction of the bounding-box diagonal "
        "(default: the library's, 1e-4; keep it below the mesh's edge lengths)",
    )
    b.add_argument(
        "--threads", type=int, metavar="N", help="worker threads (default 0 = all cores)"
    )
    b.add_argument(
        "--no-check", action="store_true", help="skip counting intersecting pairs (faster)"
    )
    b.add_argument("-q", "--quiet", action="store_true", help="no progress bar")

    s = commands.add_parser(
        "stitch",
        help="assemble chunked bakes (bake --frames A:B) into one OUTPUT",
        description="Merge the cache layers of chunk stages written by `bake --frames` "
        "into one cache layer and write OUTPUT sublayering it over the common input.",
    )
    s.add_argument("chunks", nargs="+", metavar="CHUNK", help="stage files written by bake")
    s.add_argument("-o", "--output", required=True, metavar="OUTPUT", help=".usda, .usdc or .usd")
    return parser


def _run_bake(args):
    """``bake``: options from ``args``, the bake, the summary on stdout."""
    if args.iterations is not None and args.iterations < 0:
        raise AdapterError("--iterations must be >= 0")
    separation = args.min_separation
    if separation is not None and not (math.isfinite(separation) and separation >= 0):
        raise AdapterError(f"--min-separation must be a finite number >= 0, not {separation}")
    options = BakeOptions(
        frames=parse_frames(args.frames) if args.frames else None,
        iterations=args.iterations,
        mush=not args.no_mush,
        collisions=not args.no_collisions,
        min_separation=separation,
        threads=args.threads,
        check=not args.no_check,
    )
    summary = bake(args.input, args.output, options, progress=not args.quiet)
    print("\n".join(summary.lines()))


def _run_stitch(args):
    """``stitch``: the chunks into ``args.output``, one line on stdout."""
    started = time.perf_counter()
    cache_path, times = stitch(args.chunks, args.output)
    print(
        f"stitched {len(args.chunks)} chunks ({len(times)} time codes, "
        f"{times[0]:g}..{times[-1]:g}) in {time.perf_counter() - started:.1f} s: "
        f"wrote {args.output} (open this) and {cache_path}"
    )


def main(argv=None):
    """Runs the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "bake":
            _run_bake(args)
        else:
            _run_stitch(args)
    except AdapterError as error:
        print(f"deltamush_usd: error: {error}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # the summary piped into `head`: the bake itself is done
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (silences the flush at exit)
    return 0
