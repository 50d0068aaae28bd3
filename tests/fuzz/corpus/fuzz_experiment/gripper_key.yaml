gripper: panda
grippers: [panda]
grasp: {frictoin: 1}
