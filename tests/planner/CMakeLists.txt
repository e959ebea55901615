stem_add_test(planner)
