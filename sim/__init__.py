"""The robotlib simulator: drivetrain physics, simulated sensors, the ``sim`` backend."""
