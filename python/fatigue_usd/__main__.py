"""``python -m fatigue_usd`` and the ``fatigue-usd`` console script."""

import sys

from . import _native


def main() -> None:
    sys.exit(_native.main(["fatigue-usd", *sys.argv[1:]]))


if __name__ == "__main__":
    main()
