import sys

from lightgrasp.cli.main import main

sys.exit(main())
