# A simple room: a bed, a chair and a nightstand between the walker and its goal.
name: simple
room: {min: [0.0, 0.0], max: [5.0, 6.0]}
obstacles:
  - {name: bed,        box: {center: [2.5, 3.0], size: [2.0, 1.0], yaw: 0.0}}
  - {name: chair,      box: {center: [1.0, 4.6], size: [0.6, 0.55], yaw: 0.3}}
  - {name: nightstand, box: {center: [4.1, 2.0], size: [0.5, 0.5], yaw: 0.0}}
object: {start: [1.0, 1.2, 0.0]}
robot:  {start: [0.4, 0.5, 0.0]}
goal:   {pose: [3.8, 4.8, 1.57], tolerance: {position: 0.3, heading: 0.3}}
