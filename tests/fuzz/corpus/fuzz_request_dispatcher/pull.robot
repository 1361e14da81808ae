¢
rex