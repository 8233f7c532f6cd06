# empty config: the defaults
