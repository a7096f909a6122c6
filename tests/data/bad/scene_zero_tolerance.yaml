# Deliver the walker from the door side of the room to the patient's bedside.
name: bedside
room: {min: [0.0, 0.0], max: [5.0, 6.0]}
obstacles:
  - {name: bed,   box: {center: [2.0, 1.5], size: [2.0, 1.0], yaw: 0.0}}
  - {name: chair, box: {center: [4.0, 3.0], size: [0.6, 0.55], yaw: 0.3}}
  - {name: cart,  polygon: [[0.5, 4.0], [1.5, 4.0], [1.5, 4.3], [0.5, 4.3]]}
object: {start: [2.0, 4.0, 0.7]}
robot:  {start: [4.5, 5.5, 3.2]}
goal:   {pose: [3.5, 2.5, 0.2], tolerance: {position: 0.0, heading: 0.3}}
