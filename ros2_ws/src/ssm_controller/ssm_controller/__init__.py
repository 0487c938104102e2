"""SSM controller: tape detection in camera frames, arm servo loop, rear steering = ratio x measured arm angle. Depends on nothing simulated."""
