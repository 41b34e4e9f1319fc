# shake::control (see README)
