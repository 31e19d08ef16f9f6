name: square
vertices: [[0, 0], [10, 0], [10, 10], [0, 10]]
edges: [[0, 1], [1, 2], [2, 3], [3, 0]]
tolerances: {angle_deg: 10, average_angle_deg: 5, ratio: 1.3, average_ratio: 1.1, max_missing_cost: 1}
