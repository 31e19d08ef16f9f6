name: x
vertices: [[0, .nan], [1e308, 0]]
edges: [[0, 1.5]]
tolerances: {ratio: 0.5}
