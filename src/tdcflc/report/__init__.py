"""tdcflc.report"""
