format: ugrasp.object/1
name: bad
shape: {type: sphere, radius: 0.03}
colour: [1, 0, 0]
