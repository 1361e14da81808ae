R
rex2freenove *freenove