# Task file of instance3: the task objects and where the task says they are.
name: instance3
objects:
  obj1: {near: loc_3x1}
  obj2: {near: loc_2x2}
  obj3: {near: loc_4x0}
goal:
- below: [loc_0x0, obj1]
- below: [loc_0x0, obj2]
- below: [loc_0x0, obj3]
max_steps: 4
