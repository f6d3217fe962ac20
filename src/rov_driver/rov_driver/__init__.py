"""
Vehicle side of the graph on a real vehicle.

The vehicle driver (navigation in, thruster commands out), the ArduSub driver (MAVLink) and the
fault emulator: what a vehicle computer installs, without the simulator.
"""
