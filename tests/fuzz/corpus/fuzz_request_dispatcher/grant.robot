¢
dog-1rex