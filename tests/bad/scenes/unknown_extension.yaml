workspace: {x: 0}
