namespace ironflight::estimation {}
