"""tdcflc.control"""
