j
rex