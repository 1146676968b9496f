format: ugrasp.object/1
name: bad
shape: {type: box, size: [0.1, .nan, 0.05]}
