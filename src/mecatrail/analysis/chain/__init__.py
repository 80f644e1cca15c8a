"""The recursive form of a train's kinematics along its chain of hitches
(:mod:`.links`: one small linear map per body, composed front to back)."""

from mecatrail.analysis.chain.links import Chain, Link, chain_of, twist_symbols

__all__ = ["Chain", "Link", "chain_of", "twist_symbols"]
