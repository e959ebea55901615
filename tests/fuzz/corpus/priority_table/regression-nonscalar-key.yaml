? [p_max]
: 3
target: human
