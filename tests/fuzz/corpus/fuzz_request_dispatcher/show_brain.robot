b
rex