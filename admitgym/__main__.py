import sys

from admitgym.cli import main

sys.exit(main())
