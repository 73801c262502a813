"""ControlStep: the DSGI realisation factor A A_s^+ of (96)."""

from __future__ import annotations

import numpy as np
from conftest import Q0, U0

from gid_pin.control import law


def test_realisation_is_A_times_the_dsgi_and_below_one(rp_controller):
    c = rp_controller()
    s = c(0.0, c.robot.configuration(Q0), U0, c.initial_reference_velocity(0.0))
    A_s = law.dsgi(s.A, s.e_u, c.params.p, c.params.scaling)
    assert s.realisation == float(s.A @ s.A_s)
    np.testing.assert_allclose(s.A_s, A_s, rtol=1e-13)
    # (96): |A|^2 / (|A|^2 + |e_u|_p^p) < 1 while e_u != 0, and exactly 1 for the unscaled CCGI
    assert 0.0 < s.realisation < 1.0
    exact = rp_controller(scaling="none")(0.0, c.robot.configuration(Q0), U0, c.initial_reference_velocity(0.0))
    assert abs(exact.realisation - 1.0) < 1e-15
