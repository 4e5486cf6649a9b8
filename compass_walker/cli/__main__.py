"""python -m compass_walker.cli"""
import sys

from . import main

sys.exit(main())
