format: ugrasp.object/1
name: bad
shape: {type: mesh, file: missing.obj, scale: -2}
