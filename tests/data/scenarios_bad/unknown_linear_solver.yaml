# expect: 7 planner.igpmp2.linear_solver must be one of dense_qr, sparse_normal_cholesky, got 'cholesky'
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
planner:
  igpmp2:
    linear_solver: cholesky
