target: human
priorities: {[a, b]: 1}
