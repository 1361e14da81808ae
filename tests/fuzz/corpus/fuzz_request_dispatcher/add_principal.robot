’
dog-2robot