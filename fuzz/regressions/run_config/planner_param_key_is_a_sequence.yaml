planner_params: {[a]: 1}
