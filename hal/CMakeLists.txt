# shake::hal (see README)
