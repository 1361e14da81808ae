²
rex