# Task file of instance1: the task objects and where the task says they are.
name: instance1
objects:
  obj1: {near: loc_0x1}
goal:
- below: [loc_2x1, obj1]
max_steps: 3
