ª
dog-1rex