"""``mecatrail.parts``: the short name of :mod:`mecatrail.model.parts` (the parts trains are
composed from), the same module object under both names.

``import mecatrail.parts``, ``from mecatrail import parts`` and ``mecatrail.parts`` all give
:mod:`mecatrail.model.parts` itself: this module puts it in its own place in
``sys.modules`` while it is imported, so the import system hands out the one module.
"""

import sys
from typing import TYPE_CHECKING

from mecatrail.model import parts

if TYPE_CHECKING:  # what a type checker sees of the module: the names of the real one
    from mecatrail.model.parts import *  # noqa: F403

sys.modules[__name__] = parts
