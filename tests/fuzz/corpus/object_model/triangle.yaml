name: tri
vertices: [[0, 0], [10, 0], [5, 8]]
edges: [[0, 1], [1, 2], [2, 0]]
