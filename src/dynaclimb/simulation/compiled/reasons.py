"""Why the compiled engine hands a state to the reference: named codes and their messages.

The compiled loop returns one of these with status UNSUPPORTED; the caller
(:func:`dynaclimb.simulation.simulate`) runs the reference over that leap
(:mod:`dynaclimb.simulation.handover`) and counts the hand-over.
"""

from __future__ import annotations

import enum

__all__ = ["Reason", "MESSAGES"]


class Reason(enum.IntEnum):
    """A state the compiled engine does not decide itself."""

    NONE = 0
    AMBIGUOUS = 1
    TOUCH_BAND = 2
    ZENO_BAND = 3
    KEEP_BAND = 4
    GAP_GRAZES = 5
    GAP_STARTS_INSIDE = 6
    STEP_UNDERFLOW = 7
    FORCE_GRAZES = 8
    FORCE_TOO_CLOSE = 9
    INCONSISTENT = 10
    TOO_MANY_CONTACTS = 11


MESSAGES = {
    Reason.NONE: "",
    Reason.AMBIGUOUS: "a contact sign test is within its tolerance band (the reference's choice "
                      "could go either way)",
    Reason.TOUCH_BAND: "at an impact another corner lies within the band around the touch distance "
                       "(a flat or wedged landing too close to call)",
    Reason.ZENO_BAND: "a corner reached a wall at nearly zeno_velocity (impact or touchdown: too "
                      "close to call)",
    Reason.KEEP_BAND: "after an impact a corner leaves its wall at nearly zeno_velocity (stays or "
                      "separates: too close to call)",
    Reason.GAP_GRAZES: "a gap guard grazes a wall (the root finder did not converge)",
    Reason.GAP_STARTS_INSIDE: "a flight gap guard starts inside a wall",
    Reason.STEP_UNDERFLOW: "the integrator's step size underflowed",
    Reason.FORCE_GRAZES: "a fixed-body force guard grazes zero or starts at it",
    Reason.FORCE_TOO_CLOSE: "a fixed-body lift-off guard starts within its tolerance band",
    Reason.INCONSISTENT: "no contact state is consistent (the reference reports it)",
    Reason.TOO_MANY_CONTACTS: "more than four corner-wall pairs would be closed at once",
}
"""What each reason means, in the words of the hand-over's message."""
