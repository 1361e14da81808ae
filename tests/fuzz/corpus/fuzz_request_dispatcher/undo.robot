Š
rex