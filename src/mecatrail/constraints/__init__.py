"""The physical laws, each written once (:mod:`.laws`), applied to every wheel and hitch of a
train (:mod:`.derive`)."""

from mecatrail.core.lazy import exports

__getattr__, __dir__ = exports(
    __name__,
    {"Constraints": "mecatrail.constraints.derive", "Row": "mecatrail.constraints.derive",
     "derive": "mecatrail.constraints.derive"},
)  # fmt: skip
