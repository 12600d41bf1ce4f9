# expect: 2 - starts with ','
, expect: 5
world: {min: [0, 0], max: [10, 10]}
