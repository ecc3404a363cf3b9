"""``python -m wectool.validation``: write the validation report (see :mod:`.report`)."""

import sys

from wectool.validation.report import main

sys.exit(main())
