"""The analyses a run performs: open loop, matched point, closed loop and simulations."""
