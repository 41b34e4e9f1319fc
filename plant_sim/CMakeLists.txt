# shake::plant_sim (see README)
