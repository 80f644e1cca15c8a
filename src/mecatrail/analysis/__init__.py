"""From the constraints to ``q_dot = G(q) u`` and what it says: counts, holonomic and
non-holonomic constraints (Lie closure on jets), integrals, the Chaplygin test, singularities."""

from mecatrail.core.lazy import exports

__getattr__, __dir__ = exports(
    __name__,
    {
        "body_map": "mecatrail.analysis.body",
        "twist": "mecatrail.analysis.body",
        "wheel_rates": "mecatrail.analysis.body",
        "Kinematics": "mecatrail.analysis.kinematics",
        "solve": "mecatrail.analysis.kinematics",
        "Analysis": "mecatrail.analysis.report",
        "Integral": "mecatrail.analysis.integrals",
        "analyze": "mecatrail.analysis.report",
        "Verdict": "mecatrail.analysis.chaplygin",
        "chaplygin_test": "mecatrail.analysis.chaplygin",
        "find_integrals": "mecatrail.analysis.integrals",
        "RankUncertainWarning": "mecatrail.analysis.liealgebra",
        "generic_rank": "mecatrail.analysis.rank",
    },
)
