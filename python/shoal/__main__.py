"""`python3 -m shoal plot|movie ...`: what `shoal plot` and `shoal movie` run."""
import sys

from .cli import main

sys.exit(main())
