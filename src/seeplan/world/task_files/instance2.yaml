# Task file of instance2: the task objects and where the task says they are.
name: instance2
objects:
  obj1: {near: loc_0x0}
goal:
- below: [loc_2x1, obj1]
max_steps: 3
