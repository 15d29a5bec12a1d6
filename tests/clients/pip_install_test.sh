#!/bin/sh
# pip install of clients/python offline (no index, no build isolation) into a scratch directory,
# from a copy of the package (a build leaves build/ and *.egg-info next to the sources), then an
# import of what was installed. $1: python3, $2: clients/python.
set -eu
python="$1"; src="$2"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cp -r "$src" "$scratch/pkg"
"$python" -m pip install --quiet --no-index --no-build-isolation --target "$scratch/site" "$scratch/pkg"
cd "$scratch"
PYTHONPATH="$scratch/site" "$python" -c 'import fftune, fftune.client; assert fftune.__version__ == "0.1.0"; print("installed", fftune.__file__)'
