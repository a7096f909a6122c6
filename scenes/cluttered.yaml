# A cluttered ward: a partition across the room leaves a 1.0 m doorway (x from 2.0 to 3.0) that the
# walker must pass to reach its goal, among eight other pieces of furniture.
name: cluttered
room: {min: [0.0, 0.0], max: [5.0, 6.0]}
obstacles:
  - {name: partition_left,  box: {center: [1.0, 3.0], size: [2.0, 0.15]}}
  - {name: partition_right, box: {center: [4.0, 3.0], size: [2.0, 0.15]}}
  - {name: bed,        box: {center: [3.8, 1.2], size: [2.0, 1.0]}}
  - {name: chair,      box: {center: [0.6, 2.2], size: [0.6, 0.55], yaw: 0.3}}
  - {name: nightstand, box: {center: [2.2, 0.35], size: [0.45, 0.4]}}
  - {name: iv_stand,   polygon: [[2.0, 4.5], [1.7147, 4.2927], [1.8237, 3.9573], [2.1763, 3.9573], [2.2853, 4.2927]]}
  - {name: cart,       box: {center: [4.2, 4.0], size: [0.8, 0.5]}}
  - {name: table,      box: {center: [1.0, 5.2], size: [1.2, 0.8]}}
  - {name: bin,        box: {center: [3.2, 5.6], size: [0.4, 0.4]}}
object: {start: [1.2, 1.2, 0.0]}
robot:  {start: [0.5, 0.5, 0.0]}
goal:   {pose: [3.5, 4.9, 1.57], tolerance: {position: 0.3, heading: 0.3}}
