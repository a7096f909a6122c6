mass: 6.0
inertia: 0.8
friction: 3.0
