# expect: 5 risk.forecast_bias_window must be >= 0, got -1
world: {min: [0, 0], max: [10, 10]}
start: {position: [1, 1]}
goal: {position: [9, 9]}
risk: {forecast_bias_window: -1}
