# placeholder: filled in by work in progress
