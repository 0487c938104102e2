"""Plant of the rear-wheel-steering SSM vehicle: dynamics, tyres, variable kinetic friction, DC motor, servos, oval course, and the node that owns simulated time (/clock)."""
